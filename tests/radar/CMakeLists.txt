# tests for radcal_radar
radcal_add_test(radcal_radar_test
  SOURCES allocation_counter.cpp ego_velocity_allocation_test.cpp ego_velocity_estimator_test.cpp
          ego_velocity_options_test.cpp doppler_noise_estimator_test.cpp
          direction_noise_test.cpp
  LIBS radcal_radar radcal_sim)
