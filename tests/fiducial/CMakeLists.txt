# tests of radcal_fiducial: the PnP core on projected points, and both estimators on rendered
# image sequences along the simulator's camera trajectory.
radcal_add_test(radcal_fiducial_test
  SOURCES pnp_solver_test.cpp chessboard_pose_estimator_test.cpp chessboard_tracker_test.cpp
          apriltag_pose_estimator_test.cpp
  LIBS radcal_fiducial radcal_render radcal_sim)
