# tests for radcal_io
radcal_add_test(radcal_io_test
  SOURCES atomic_file_test.cpp byte_capture_test.cpp candump_test.cpp decimal_time_test.cpp
          radar_csv_test.cpp streaming_readers_test.cpp tum_poses_test.cpp
  LIBS radcal_io)
target_sources(radcal_io_test PRIVATE atomic_file_writer_test.cpp)

# Fuzz seeds for the text readers: small valid files written at configure time (kept out of the
# source tree), covering comments, CRLF, several frames and Unix-epoch stamps.
set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
file(WRITE ${seed_dir}/radar.csv
  "timestamp_s,frame,x,y,z,doppler,snr_db,noise_db\n"
  "1700000000.050000000,17,0.5,4.25,-0.125,-1.5,18.75,-3\n"
  "1700000000.050000000,17,1e-3,2,0,0.25,30.5,12\n"
  "1700000000.100000000,18,-3.5,7.125,1.5,-0.75,9.5,8\r\n")
file(WRITE ${seed_dir}/poses.tum
  "# timestamp tx ty tz qx qy qz qw\n"
  "1700000000.000000000 1 2 3 0 0 0 1\n"
  "1700000000.033333333 1.5 -2 0.25 0.5 0.5 0.5 0.5\n"
  "\n"
  "1700000000.066666667\t-1\t0\t0\t0\t0.70710678118654752\t0\t0.70710678118654752\n")
file(WRITE ${seed_dir}/poses_segments.tum
  "# segment 0\n"
  "1700000000.000000000 1 2 3 0 0 0 1\n"
  "# segment 1\n"
  "1700000000.033333333 0 0 0 0 0 0 1\n"
  "1700000000.066666667 0.5 0 0 0 0 0 1\n")
file(WRITE ${seed_dir}/poses_covariance.tum
  "# segment 0\n"
  "1700000000.000000000 1 2 3 0 0 0 1\n"
  "# covariance 1e-06 0 0 2.5e-07 0 0 1e-06 0 0 0 0 1.0000000000000002e-06 0 0 0 4e-06 0 0 "
  "4e-06 -1.25e-07 9e-06\n"
  "1700000000.033333333 1.5 -2 0.25 0.5 0.5 0.5 0.5\n"
  "# segment 1\n"
  "1700000000.066666667 0 0 0 0 0 0 1\r\n"
  "#covariance 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\r\n")
radcal_add_fuzzer(text_formats
  SOURCES text_format_fuzz.cpp
  LIBS radcal_io
  SEEDS ${seed_dir}/radar.csv ${seed_dir}/poses.tum ${seed_dir}/poses_segments.tum
        ${seed_dir}/poses_covariance.tum)
