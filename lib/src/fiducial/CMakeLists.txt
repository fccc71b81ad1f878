# radcal_fiducial: metric camera egomotion from a chessboard or AprilTags (OpenCV, libapriltag).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
# libapriltag (Debian libapriltag-dev) ships a pkg-config file without include flags and no CMake
# package: its headers are <apriltag/apriltag.h>. The image functions (image_u8_destroy, ...) live in
# the package's second library.
find_path(APRILTAG_INCLUDE_DIR apriltag/apriltag.h REQUIRED)
find_library(APRILTAG_LIBRARY apriltag REQUIRED)
find_library(APRILTAG_UTILS_LIBRARY apriltag-utils REQUIRED)

add_library(radcal_fiducial STATIC
  apriltag_family.cpp
  apriltag_layout.cpp
  apriltag_pose_estimator.cpp
  chessboard_pose_estimator.cpp
  chessboard_tracker.cpp
  fiducial_status.cpp
  gray_image.cpp
  pnp_solver.cpp)
target_include_directories(radcal_fiducial SYSTEM PUBLIC ${APRILTAG_INCLUDE_DIR})
target_link_libraries(radcal_fiducial
  PUBLIC radcal_camera radcal_geometry radcal_core ${OpenCV_LIBS} ${APRILTAG_LIBRARY}
         ${APRILTAG_UTILS_LIBRARY}
  PRIVATE radcal_compile_options)
