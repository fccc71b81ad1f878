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
