# tests of radcal_vo: the geometric core on projected points, the tracker on warped textures, and the
# whole odometry on sequences rendered from the simulator's camera trajectory.
radcal_add_test(radcal_vo_test
  SOURCES feature_tracker_test.cpp pnp_pose_test.cpp triangulation_test.cpp
          two_view_initializer_test.cpp visual_odometry_test.cpp vo_options_test.cpp
          window_bundle_adjuster_test.cpp
  LIBS radcal_vo radcal_render radcal_sim opencv_imgproc)
# Sanitizer builds run the rendered accuracy test on a shorter sequence (the code paths are the
# same); the 30 s figure is checked in the normal build.
if(RADCAL_SANITIZE)
  target_compile_definitions(radcal_vo_test PRIVATE RADCAL_VO_SHORT_SEQUENCES)
endif()
