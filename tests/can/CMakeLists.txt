# tests for radcal_can
radcal_add_test(radcal_can_test
  SOURCES can_transport_test.cpp candump_recorder_test.cpp ti_can_encoder_test.cpp
          ti_can_reassembler_test.cpp
  LIBS radcal_can)
# The SocketCAN conversions are internal to the library; their test reads the private header.
target_include_directories(radcal_can_test PRIVATE ${PROJECT_SOURCE_DIR}/drivers/can/src)

# Fuzz targets. Their seeds are written into the build folder at test time from the real SDK 3.3
# capture (packets cut into TI CAN frames and candump lines), never stored in the source tree.
set(RADCAL_CAN_CAPTURE ${RADCAL_TEST_DATA_DIR}/ti-uart/xwr68xx_sdk3.3_oob_stream.dat)
set(RADCAL_CAN_SEED_DIR ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
set(RADCAL_TI_CAN_SEEDS
  ${RADCAL_CAN_SEED_DIR}/ti_can_capture_fd.bin
  ${RADCAL_CAN_SEED_DIR}/ti_can_capture_classic.bin
  ${RADCAL_CAN_SEED_DIR}/ti_can_faults_fd.bin)
set(RADCAL_CANDUMP_SEEDS
  ${RADCAL_CAN_SEED_DIR}/candump_ti_canfd.log
  ${RADCAL_CAN_SEED_DIR}/candump_kinds.log)
add_executable(radcal_can_fuzz_seeds can_fuzz_seeds.cpp)
target_link_libraries(radcal_can_fuzz_seeds PRIVATE radcal_can radcal_compile_options)
radcal_add_fuzz_seeds(can_fuzz_seed_files
  GENERATOR radcal_can_fuzz_seeds
  ARGS ${RADCAL_CAN_SEED_DIR} ${RADCAL_CAN_CAPTURE})

radcal_add_fuzzer(ti_can_reassembler
  SOURCES ti_can_reassembler_fuzz.cpp
  LIBS radcal_can
  SEEDS ${RADCAL_TI_CAN_SEEDS}
  SEEDS_FROM_TEST_DATA SEEDS_FIXTURE can_fuzz_seed_files)
radcal_add_fuzzer(candump
  SOURCES candump_fuzz.cpp
  LIBS radcal_io
  SEEDS ${RADCAL_CANDUMP_SEEDS}
  SEEDS_FROM_TEST_DATA SEEDS_FIXTURE can_fuzz_seed_files)
