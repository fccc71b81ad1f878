radcal_add_test(radcal_sources_test SOURCES recorded_sources_test.cpp LIBS radcal_sources)
target_include_directories(radcal_sources_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# Stamps of a pseudo-terminal fed at the real line rate: alone, not beside parallel tests.
radcal_add_test(radcal_live_sources_test RUN_SERIAL
  SOURCES live_serial_radar_source_test.cpp live_can_radar_source_test.cpp
          live_pose_source_test.cpp
  LIBS radcal_sources radcal_can radcal_ti_mmwave radcal_lcm_pose)
