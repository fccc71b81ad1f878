# The `radcal` command-line tool: offline simulate / decode / ego-velocity / calibrate /
# camera-poses on files.
add_executable(radcal
  main.cpp
  command_line.cpp
  radar_log_options.cpp
  simulate_command.cpp
  decode_command.cpp
  ego_velocity_command.cpp
  record_can_command.cpp
  calibration_json.cpp
  calibrate_command.cpp
  camera_poses_command.cpp)
target_link_libraries(radcal PRIVATE radcal_sim radcal_io radcal_replay radcal_radar radcal_calib radcal_rosbag radcal_can radcal_ti_mmwave
                                     radcal_camera radcal_fiducial radcal_vo radcal_camera_capture opencv_imgproc
                                     nlohmann_json::nlohmann_json spdlog::spdlog
                                     radcal_compile_options)
