# tests of radcal_render.
radcal_add_test(radcal_render_test
  SOURCES renderer_test.cpp
  LIBS radcal_render opencv_calib3d opencv_imgproc opencv_video)
