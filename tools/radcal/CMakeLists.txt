# The `radcal` command-line tool: offline simulate / decode / ego-velocity / calibrate /
# camera-poses on files.
# The option parser, shared with radcald.
add_library(radcal_command_line STATIC command_line.cpp)
target_include_directories(radcal_command_line PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(radcal_command_line PUBLIC radcal_core PRIVATE radcal_compile_options)

# The client of radcald's control socket and the status in words; no daemon code.
add_library(radcal_control_client STATIC control_client.cpp status_text.cpp)
target_include_directories(radcal_control_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(radcal_control_client PUBLIC radcal_core nlohmann_json::nlohmann_json
                                            PRIVATE radcal_platform radcal_compile_options)

add_executable(radcal
  main.cpp
  radar_log_options.cpp
  simulate_command.cpp
  decode_command.cpp
  ego_velocity_command.cpp
  record_can_command.cpp
  calibrate_command.cpp
  camera_poses_command.cpp
  timeline_command.cpp)
target_sources(radcal PRIVATE control_commands.cpp)
target_link_libraries(radcal PRIVATE radcal_control_client)
target_link_libraries(radcal PRIVATE radcal_command_line radcal_state radcal_sim radcal_io radcal_replay radcal_radar radcal_calib radcal_calib_json radcal_rosbag radcal_can radcal_ti_mmwave
                                     radcal_camera radcal_fiducial radcal_vo radcal_camera_capture opencv_imgproc
                                     nlohmann_json::nlohmann_json spdlog::spdlog
                                     radcal_compile_options)
# Frames into poses (sources::FramePoseEstimator), shared with radcald.
target_link_libraries(radcal PRIVATE radcal_sources)
