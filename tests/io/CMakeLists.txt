# tests for radcal_io
radcal_add_test(radcal_io_test
  SOURCES atomic_file_test.cpp byte_capture_test.cpp candump_test.cpp decimal_time_test.cpp
          radar_csv_test.cpp tum_poses_test.cpp
  LIBS radcal_io)
