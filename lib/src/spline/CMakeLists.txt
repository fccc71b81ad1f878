# radcal_spline: uniform cumulative B-splines on R^3 and SO(3) (header-only evaluation, a Ceres
# helper for cost functors) and the least-squares fit of a pose spline, which needs Ceres.
add_library(radcal_spline STATIC pose_spline_fit.cpp)
target_link_libraries(radcal_spline PUBLIC radcal_geometry Ceres::ceres PRIVATE radcal_compile_options)
