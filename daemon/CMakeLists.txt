# radcald, the on-vehicle service (README.md beside this file). One target_sources line per file,
# so that each part of the daemon adds its sources without touching the others' lines.
find_package(yaml-cpp 0.7 REQUIRED)

# radcald_config: the YAML configuration, its schema, loader and checks.
add_library(radcald_config STATIC)
target_sources(radcald_config PRIVATE src/daemon_config.cpp)
target_sources(radcald_config PRIVATE src/config_schema.cpp)
target_sources(radcald_config PRIVATE src/config_validation.cpp)
target_sources(radcald_config PRIVATE src/config_loader.cpp)
target_include_directories(radcald_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(radcald_config PUBLIC radcal_core
                                     PRIVATE yaml-cpp radcal_serial radcal_compile_options)

# radcald_runtime: the daemon's composition (channels, worker, estimator loop, state mapping),
# everything of radcald but its main, so that tests drive it directly.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(radcald_runtime STATIC)
target_sources(radcald_runtime PRIVATE src/calibration_worker.cpp)
target_sources(radcald_runtime PRIVATE src/radar_channel.cpp)
target_sources(radcald_runtime PRIVATE src/estimator.cpp)
target_sources(radcald_runtime PRIVATE src/state_mapping.cpp)
target_sources(radcald_runtime PRIVATE src/runtime_options.cpp)
target_sources(radcald_runtime PRIVATE src/daemon.cpp)
target_sources(radcald_runtime PRIVATE src/logging.cpp)
target_sources(radcald_runtime PRIVATE src/systemd_notifier.cpp)
target_sources(radcald_runtime PRIVATE src/source_factory.cpp)
target_sources(radcald_runtime PRIVATE src/control_server.cpp)
target_sources(radcald_runtime PRIVATE src/control_handler.cpp)
target_include_directories(radcald_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcald_runtime
  PUBLIC radcald_config radcal_online radcal_state radcal_calib radcal_calib_json radcal_sources
         radcal_platform radcal_replay Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog radcal_io PkgConfig::SYSTEMD radcal_compile_options)
# The live sources and their drivers, opened by the source factory.
target_link_libraries(radcald_runtime PRIVATE radcal_can radcal_lcm_pose radcal_camera_capture radcal_camera)

add_executable(radcald src/radcald_main.cpp)
target_compile_definitions(radcald PRIVATE RADCAL_VERSION="${PROJECT_VERSION}")
target_link_libraries(radcald PRIVATE radcald_runtime radcal_command_line spdlog::spdlog
                                      radcal_compile_options)
