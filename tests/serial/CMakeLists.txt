# Serial driver tests run against real pseudo-terminals (openpty, from libutil).
radcal_add_test(radcal_serial_test
  SOURCES serial_port_test.cpp serial_byte_source_test.cpp
  LIBS radcal_serial spdlog::spdlog util)
