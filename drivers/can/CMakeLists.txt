# radcal_can: the TI CAN / CAN-FD scheme (encoder, reassembler, radar decoder) and the CAN
# transports behind one seam (SocketCAN, candump log replay, a scripted fake), plus the recorder.
add_library(radcal_can STATIC
  src/candump_log_transport.cpp
  src/candump_log_writer.cpp
  src/candump_recorder.cpp
  src/fake_can_transport.cpp
  src/socketcan_frame.cpp
  src/socketcan_transport.cpp
  src/ti_can_encoder.cpp
  src/ti_can_options.cpp
  src/ti_can_radar_decoder.cpp
  src/ti_can_reassembler.cpp)
target_include_directories(radcal_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_can PUBLIC radcal_core radcal_io radcal_platform radcal_ti_mmwave
                                 PRIVATE radcal_compile_options)
