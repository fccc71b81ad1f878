# radcal_sim: deterministic radar/camera scenario generator with ground truth.
add_library(radcal_sim STATIC
  camera_simulator.cpp
  kinematic_state.cpp
  mounting.cpp
  mounting_knock.cpp
  radar_simulator.cpp
  random.cpp
  scenario.cpp
  scene.cpp
  sensor_rig.cpp
  trajectory.cpp)
target_link_libraries(radcal_sim
  PUBLIC radcal_geometry radcal_core
  PRIVATE radcal_camera radcal_fiducial radcal_compile_options)
