# radcal_camera_capture: camera frames from V4L2 devices, GStreamer pipelines, video files and
# EuRoC image folders, read on a capture thread that reconnects with backoff and hands the freshest
# frames over through a bounded queue. Stamps share the radar's host clock (radcal_platform).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
add_library(radcal_camera_capture STATIC
  src/camera_capture.cpp
  src/captured_frame.cpp
  src/euroc_folder_grabber.cpp
  src/video_backend.cpp
  src/video_capture_grabber.cpp)
target_include_directories(radcal_camera_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_camera_capture
  PUBLIC radcal_core radcal_platform opencv_core Threads::Threads
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio spdlog::spdlog radcal_compile_options)
