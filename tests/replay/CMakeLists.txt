radcal_add_test(radcal_replay_test SOURCES radar_log_test.cpp radar_log_streaming_test.cpp
                LIBS radcal_replay radcal_radar)
target_include_directories(radcal_replay_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
