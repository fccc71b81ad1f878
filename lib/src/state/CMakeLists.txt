# radcal_state: the daemon's state directory (active calibration per radar, history log), written
# so that a crash at any moment leaves whole files. Knows JSON and files, not the estimator.
add_library(radcal_state STATIC)
target_sources(radcal_state PRIVATE daemon_state.cpp)
target_sources(radcal_state PRIVATE exact_time_json.cpp)
target_sources(radcal_state PRIVATE state_files.cpp)
target_sources(radcal_state PRIVATE history_log.cpp)
target_sources(radcal_state PRIVATE state_store.cpp)
# The history as a table for people (radcald's replay summary, `radcal timeline`).
target_sources(radcal_state PRIVATE timeline.cpp)
target_link_libraries(radcal_state
  PUBLIC radcal_core radcal_geometry nlohmann_json::nlohmann_json
  PRIVATE radcal_io fmt::fmt radcal_compile_options)
