# tests for radcal_calib: the initialisation (camera velocity, closed form).
radcal_add_test(radcal_calib_init_test
  SOURCES camera_velocity_test.cpp closed_form_calibration_test.cpp closed_form_options_test.cpp
  LIBS radcal_calib radcal_radar radcal_sim)
