# tests for radcal_state: names, the history log, the store, and the store under kill -9.
# radcal_calib_json only for the check that active.json reads as an extrinsic file.
radcal_add_test(radcal_state_test
  SOURCES daemon_state_test.cpp history_log_test.cpp state_store_test.cpp
          state_store_crash_test.cpp
  LIBS radcal_state radcal_calib_json)
