# radcal_spline: uniform cumulative B-splines on R^3 and SO(3); fitting needs Ceres.
add_library(radcal_spline INTERFACE)
target_link_libraries(radcal_spline INTERFACE radcal_geometry)
