# tests for radcal_rosbag
find_package(BZip2 REQUIRED)
radcal_add_test(radcal_rosbag_test
  SOURCES bag_test.cpp bag_writer.cpp point_cloud2_test.cpp pose_message_test.cpp
          sample_bag_test.cpp
          bag_stream_test.cpp
  LIBS radcal_rosbag BZip2::BZip2 ${RADCAL_LZ4_LIBRARY})

# The sample bag is 4 MB: the replay runner feeds it whole and in 1 KiB pieces; for a real
# libFuzzer run give -max_len (e.g. -max_len=65536) so mutations stay fast.
radcal_add_fuzzer(rosbag
  SOURCES rosbag_fuzz.cpp
  LIBS radcal_rosbag
  SEEDS ${RADCAL_TEST_DATA_DIR}/rosbag/iwr6843aop_imu_demo.bag
  SEEDS_FROM_TEST_DATA)
