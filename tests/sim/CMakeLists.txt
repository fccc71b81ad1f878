# tests for radcal_sim
radcal_add_test(radcal_sim_test
  SOURCES camera_simulator_test.cpp radar_simulator_test.cpp random_test.cpp scenario_test.cpp
          trajectory_test.cpp
  LIBS radcal_sim)
