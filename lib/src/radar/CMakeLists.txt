# radcal_radar: robust radar ego-velocity from the Doppler of the static world.
add_library(radcal_radar STATIC
  doppler_noise_estimator.cpp
  ego_velocity_estimator.cpp
  ego_velocity_options.cpp
  ego_velocity_status.cpp)
target_link_libraries(radcal_radar
  PUBLIC radcal_core Eigen3::Eigen
  PRIVATE radcal_compile_options)
