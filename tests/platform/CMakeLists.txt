radcal_add_test(radcal_platform_test
  SOURCES bounded_queue_test.cpp clock_test.cpp stop_signal_test.cpp
  LIBS radcal_platform)
radcal_add_test(radcal_arrival_clock_mapper_test SOURCES arrival_clock_mapper_test.cpp
                LIBS radcal_platform)
