# End to end: frames rendered from the simulator's trajectory -> visual odometry -> calibration
# against the simulator's radar. Reuses the rendered sequences of the vo tests.
radcal_add_test(radcal_e2e_test SOURCES vo_calibration_test.cpp
  LIBS radcal_calib radcal_vo radcal_render radcal_radar radcal_sim opencv_imgproc)
target_include_directories(radcal_e2e_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/vo)
# Sanitizer builds run ~10x slower: a shorter sequence through the same code.
if(RADCAL_SANITIZE)
  target_compile_definitions(radcal_e2e_test PRIVATE RADCAL_E2E_SHORT_SEQUENCE)
endif()
