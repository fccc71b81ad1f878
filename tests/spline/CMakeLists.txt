radcal_add_test(radcal_spline_test
  SOURCES spline_basis_test.cpp vector_spline_test.cpp so3_spline_test.cpp
          ceres_spline_helper_test.cpp pose_spline_fit_test.cpp
  LIBS radcal_spline)
