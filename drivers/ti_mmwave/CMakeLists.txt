# radcal_ti_mmwave: TI mmWave frame packets (SDK 1.x/2.x/3.x out-of-box demo and the 3-D People
# Counting lab), their streaming UART decoder, cycle-counter timestamps and the replay of a
# host-timestamped chunk container (the container itself is a recorded format: radcal_io).
add_library(radcal_ti_mmwave STATIC
  src/cpu_cycle_clock.cpp
  src/frame_packet.cpp
  src/host_timestamped_chunks.cpp
  src/people_counting_packet.cpp
  src/uart_frame_decoder.cpp)
target_include_directories(radcal_ti_mmwave PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_ti_mmwave PUBLIC radcal_core radcal_io PRIVATE radcal_platform radcal_compile_options)
