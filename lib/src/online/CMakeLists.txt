# radcal_online: the online calibration, fed one window's calibration at a time by the daemon.
# Plain classes on plain structs, time passed in: no threads, no I/O. One target_sources line per
# file, so that every part of the module adds its sources without touching the others' lines.
add_library(radcal_online STATIC)
target_link_libraries(radcal_online
  PUBLIC radcal_core radcal_geometry radcal_calib
  PRIVATE radcal_compile_options)
# The estimate of one window, built from its calibration report.
target_sources(radcal_online PRIVATE calibration_estimate.cpp)
# The sliding window of measurements, its egomotion spline and the excitation monitor.
target_sources(radcal_online PRIVATE online_pose_spline.cpp)
target_sources(radcal_online PRIVATE sliding_window.cpp)
target_sources(radcal_online PRIVATE excitation_monitor.cpp)
# The decisions on each window's estimate: gate, fusion, drift, and the supervisor composing them.
target_sources(radcal_online PRIVATE acceptance_gate.cpp)
target_sources(radcal_online PRIVATE calibration_fusion.cpp)
target_sources(radcal_online PRIVATE chi_square.cpp)
target_sources(radcal_online PRIVATE drift_detector.cpp)
target_sources(radcal_online PRIVATE calibration_supervisor.cpp)
