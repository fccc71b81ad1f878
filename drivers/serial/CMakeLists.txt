# radcal_serial: raw-mode UART ports read through ppoll, and a byte source that reconnects when
# the device vanishes. Linux only (termios, eventfd).
add_library(radcal_serial STATIC
  src/serial_byte_source.cpp
  src/serial_port.cpp)
target_include_directories(radcal_serial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(radcal_serial PUBLIC radcal_core radcal_platform PRIVATE spdlog::spdlog radcal_compile_options)
