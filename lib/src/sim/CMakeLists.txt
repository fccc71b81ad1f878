# radcal_sim: deterministic radar/camera scenario generator with ground truth.
add_library(radcal_sim INTERFACE)
target_link_libraries(radcal_sim INTERFACE radcal_geometry)
