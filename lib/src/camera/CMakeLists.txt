# radcal_camera: pinhole intrinsics with radial-tangential or equidistant distortion, and their
# loaders (OpenCV calibration YAML through cv::FileStorage, Kalibr camchain through yaml-cpp).
find_package(yaml-cpp REQUIRED GLOBAL)
add_library(radcal_camera STATIC camera_model.cpp load_camera_model.cpp)
target_link_libraries(radcal_camera
  PUBLIC radcal_core Eigen3::Eigen opencv_core
  PRIVATE yaml-cpp radcal_compile_options)
