# End-to-end tests of the radcal executable.
radcal_add_test(radcal_cli_test SOURCES simulate_command_test.cpp radar_commands_test.cpp
                calibrate_command_test.cpp
                LIBS radcal_io radcal_replay nlohmann_json::nlohmann_json)
target_compile_definitions(radcal_cli_test PRIVATE RADCAL_CLI_PATH="$<TARGET_FILE:radcal>")
add_dependencies(radcal_cli_test radcal)
