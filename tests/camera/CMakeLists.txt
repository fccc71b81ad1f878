# tests of radcal_camera.
radcal_add_test(radcal_camera_test
  SOURCES camera_model_test.cpp load_camera_model_test.cpp
  LIBS radcal_camera)
