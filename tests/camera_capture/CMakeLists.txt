# Camera capture tests: real files (video, EuRoC folders) written by the tests, a GStreamer test
# pipeline where OpenCV has GStreamer, and test doubles behind the FrameGrabber and VideoBackend
# seams for what this machine has no hardware for (a V4L2 device, unplugging it).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs videoio)
radcal_add_test(radcal_camera_capture_test
  SOURCES camera_capture_test.cpp euroc_folder_grabber_test.cpp
          video_capture_grabber_test.cpp
  LIBS radcal_camera_capture opencv_imgcodecs opencv_videoio spdlog::spdlog)
target_include_directories(radcal_camera_capture_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
