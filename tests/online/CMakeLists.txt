# tests for radcal_online: one executable per part of the module, each on plain inputs built in
# the test (no solver runs), so that they take milliseconds.
# The sliding window, its egomotion spline and the excitation monitor, on simulated motion.
radcal_add_test(radcal_online_window_test
  SOURCES online_pose_spline_test.cpp sliding_window_test.cpp excitation_monitor_test.cpp
  LIBS radcal_online radcal_sim)
# The decisions on each window: gate, fusion, drift, supervisor, on reports built in the test.
radcal_add_test(radcal_online_supervisor_test
  SOURCES acceptance_gate_test.cpp calibration_estimate_test.cpp calibration_fusion_test.cpp
          calibration_supervisor_test.cpp chi_square_test.cpp drift_detector_test.cpp
  LIBS radcal_online)
