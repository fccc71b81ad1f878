# tests of radcal_camera; OpenCV's calib3d is the reference the projections are compared with.
radcal_add_test(radcal_camera_test
  SOURCES camera_model_test.cpp load_camera_model_test.cpp
  LIBS radcal_camera opencv_calib3d)
