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
