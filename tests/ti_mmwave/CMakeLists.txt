# tests for radcal_ti_mmwave: packet codecs, the streaming UART decoder on the real captures,
# cycle-counter timestamps, the host-timestamped chunk container; and the ti_uart fuzz target.
radcal_add_test(radcal_ti_mmwave_test
  SOURCES cpu_cycle_clock_test.cpp
          frame_packet_test.cpp
          host_timestamped_chunks_test.cpp
          uart_frame_decoder_test.cpp
  LIBS radcal_ti_mmwave radcal_io)

set(RADCAL_TI_UART_SEEDS
  ${RADCAL_TEST_DATA_DIR}/ti-uart/xwr68xx_sdk3.3_oob_stream.dat
  ${RADCAL_TEST_DATA_DIR}/ti-uart/xwr1642_sdk2.0_vital_signs.bin
  ${RADCAL_TEST_DATA_DIR}/ti-uart/iwr6843_people_counting_3d_sdk3.5.bin
  ${RADCAL_TEST_DATA_DIR}/ti-uart/awr1843_sdk3.6_host_timestamped_chunks.bin)
radcal_add_fuzzer(ti_uart
  SOURCES ti_uart_fuzz.cpp
  LIBS radcal_ti_mmwave
  SEEDS ${RADCAL_TI_UART_SEEDS}
  SEEDS_FROM_TEST_DATA)
