# tests for radcal_calib: the initialisation (camera velocity, closed form).
radcal_add_test(radcal_calib_init_test
  SOURCES camera_velocity_test.cpp closed_form_calibration_test.cpp closed_form_options_test.cpp
          motion_excitation_test.cpp
  LIBS radcal_calib radcal_radar radcal_sim)
# tests for the batch problem from an initial guess.
radcal_add_test(radcal_calib_batch_test
  SOURCES batch_calibrator_test.cpp doppler_angle_correction_test.cpp
          held_direction_manifold_test.cpp identifiability_test.cpp residual_radar_span_test.cpp
          static_scene_check_test.cpp
  LIBS radcal_calib radcal_radar radcal_sim)
# tests of the whole offline pipeline (no initial guess).
radcal_add_test(radcal_calib_pipeline_test SOURCES calibration_pipeline_test.cpp
  LIBS radcal_calib radcal_radar radcal_sim)
# scale segments: several camera trajectories with their own scales, one shared extrinsic.
radcal_add_test(radcal_calib_segments_test SOURCES segmented_calibration_test.cpp
  LIBS radcal_calib radcal_radar radcal_sim)
# result.json and the extrinsic files, shared by the radcal tool and the daemon.
radcal_add_test(radcal_calib_json_test SOURCES calibration_json_test.cpp LIBS radcal_calib_json)
