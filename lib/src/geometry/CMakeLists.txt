# radcal_geometry: header-only SO(3)/SE(3) math templated on the scalar (double, float, ceres::Jet).
add_library(radcal_geometry INTERFACE)
target_link_libraries(radcal_geometry INTERFACE radcal_core Eigen3::Eigen)
