# radcald's configuration: schema, loader, shipped files.
radcal_add_test(radcald_config_test SOURCES config_test.cpp LIBS radcald_config yaml-cpp)
target_include_directories(radcald_config_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The configuration's defaults held to those of the options they feed: links the libraries only
# for their options structs.
radcal_add_test(radcald_config_defaults_test SOURCES config_defaults_test.cpp
                LIBS radcald_config radcal_calib radcal_radar radcal_serial radcal_can
                     radcal_replay radcal_ti_mmwave radcal_camera_capture radcal_lcm_pose
                     radcal_fiducial radcal_online)

# The source factory: every configured kind opened, unopenable devices named.
radcal_add_test(radcald_source_factory_test SOURCES source_factory_test.cpp
                LIBS radcald_runtime radcal_ti_mmwave opencv_imgcodecs)
target_include_directories(radcald_source_factory_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# radcald's control socket: the server over real Unix sockets, and the protocol on a running
# daemon driven through the real `radcal` tool.
radcal_add_test(radcald_control_server_test SOURCES control_server_test.cpp
                LIBS radcald_runtime radcal_control_client)
target_include_directories(radcald_control_server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
radcal_add_test(radcald_control_daemon_test SOURCES control_daemon_test.cpp
                LIBS radcald_runtime radcal_control_client radcal_sim radcal_io radcal_state
                     radcal_geometry)
target_include_directories(radcald_control_daemon_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(radcald_control_daemon_test PRIVATE RADCAL_CLI_PATH="$<TARGET_FILE:radcal>")
add_dependencies(radcald_control_daemon_test radcal)

# radcald end to end: simulated recordings (radcal simulate) replayed through the radcald
# executable, its state directory read back as a user reads it. Every test named *LongReplay*
# replays minutes of data and is left out of the sanitizer run (CMakePresets.json, asan).
function(radcald_add_replay_test name)
  radcal_add_test(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE RADCAL_PATH="$<TARGET_FILE:radcal>"
                                             RADCALD_PATH="$<TARGET_FILE:radcald>")
  add_dependencies(${name} radcal radcald)
endfunction()
radcald_add_replay_test(radcald_knock_replay_test SOURCES knock_replay_test.cpp
                        LIBS radcal_calib_json nlohmann_json::nlohmann_json)
radcald_add_replay_test(radcald_constant_mounting_replay_test
                        SOURCES constant_mounting_replay_test.cpp
                        LIBS radcal_calib_json nlohmann_json::nlohmann_json)
radcald_add_replay_test(radcald_vehicle_replay_test SOURCES vehicle_replay_test.cpp
                        LIBS radcald_runtime radcal_io radcal_calib_json
                             nlohmann_json::nlohmann_json)
radcald_add_replay_test(radcald_faults_replay_test SOURCES faults_replay_test.cpp
                        LIBS radcald_runtime radcal_calib_json spdlog::spdlog
                             nlohmann_json::nlohmann_json)
# Signals, sd_notify and configuration errors: short paced replays, run under the sanitizers too.
# A stop within 2 s and watchdog pings on a 100 ms beat: alone, not beside parallel tests.
radcald_add_replay_test(radcald_signals_notify_test RUN_SERIAL SOURCES signals_notify_test.cpp
                        LIBS radcal_calib_json nlohmann_json::nlohmann_json)
