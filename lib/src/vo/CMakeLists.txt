# radcal_vo: targetless monocular visual odometry (KLT tracks, five-point initialisation, PnP
# tracking, windowed bundle adjustment).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video calib3d)
add_library(radcal_vo STATIC
  feature_tracker.cpp
  pnp_pose.cpp
  triangulation.cpp
  two_view_initializer.cpp
  visual_odometry.cpp
  vo_frame_result.cpp
  vo_map.cpp
  vo_options.cpp
  window_bundle_adjuster.cpp)
target_link_libraries(radcal_vo
  PUBLIC radcal_camera radcal_core radcal_geometry opencv_core opencv_imgproc opencv_video opencv_calib3d
         Ceres::ceres
  PRIVATE radcal_compile_options)
