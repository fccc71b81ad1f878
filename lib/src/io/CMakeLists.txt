# radcal_io: strict readers and writers for the file formats radcal exchanges
# (decimal time, TUM poses, radar CSV, candump logs, raw byte captures, the host-timestamped chunk
# container), all written atomically.
add_library(radcal_io STATIC
  atomic_file.cpp
  byte_capture.cpp
  can_frame.cpp
  candump.cpp
  chunked_byte_reader.cpp
  decimal_time.cpp
  host_timestamped_chunks.cpp
  radar_csv.cpp
  text_input.cpp
  tum_poses.cpp)
target_link_libraries(radcal_io PUBLIC radcal_core Eigen3::Eigen PRIVATE radcal_compile_options)
# A file written in pieces that appears under its name only when complete.
target_sources(radcal_io PRIVATE atomic_file_writer.cpp)
