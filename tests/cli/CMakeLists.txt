# End-to-end tests of the radcal executable.
radcal_add_test(radcal_cli_test SOURCES simulate_command_test.cpp radar_commands_test.cpp
                calibrate_command_test.cpp
                LIBS radcal_io radcal_replay radcal_sim radcal_can radcal_ti_mmwave radcal_calib_json
                     nlohmann_json::nlohmann_json)
target_compile_definitions(radcal_cli_test PRIVATE RADCAL_CLI_PATH="$<TARGET_FILE:radcal>")
add_dependencies(radcal_cli_test radcal)

# `radcal camera-poses` on rendered frames: its own target, because rendering and the test scenes
# need the render and simulation libraries that the other CLI tests do without.
radcal_add_test(radcal_camera_poses_cli_test SOURCES camera_poses_command_test.cpp
                LIBS radcal_io radcal_render radcal_sim radcal_camera radcal_fiducial
                     opencv_imgcodecs opencv_videoio)
target_compile_definitions(radcal_camera_poses_cli_test PRIVATE RADCAL_CLI_PATH="$<TARGET_FILE:radcal>")
add_dependencies(radcal_camera_poses_cli_test radcal)
