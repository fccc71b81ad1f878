# tests for radcal_geometry; Ceres supplies ceres::Jet for the autodiff cases.
radcal_add_test(radcal_geometry_test
  SOURCES so3_test.cpp quaternion_test.cpp se3_test.cpp project_to_so3_test.cpp
  LIBS radcal_geometry Ceres::ceres)
