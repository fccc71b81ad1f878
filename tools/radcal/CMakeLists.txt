# The `radcal` command-line tool: offline simulate / decode / calibrate on files.
add_executable(radcal main.cpp command_line.cpp simulate_command.cpp)
target_link_libraries(radcal PRIVATE radcal_sim radcal_io nlohmann_json::nlohmann_json
                                     spdlog::spdlog radcal_compile_options)
