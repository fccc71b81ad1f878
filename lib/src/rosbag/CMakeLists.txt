# radcal_rosbag: a strict reader of ROS1 bags (format 2.0; chunks uncompressed, bz2 or lz4) and
# decoders of the messages radcal uses (PointCloud2 radar scans, PoseStamped and Odometry).
find_package(BZip2 REQUIRED)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(RADCAL_LZ4 QUIET IMPORTED_TARGET GLOBAL liblz4)
endif()
# The tests build lz4 chunks as well, so the choice is kept in the cache for tests/rosbag.
if(TARGET PkgConfig::RADCAL_LZ4)
  set(RADCAL_LZ4_LIBRARY PkgConfig::RADCAL_LZ4 CACHE INTERNAL "liblz4 for radcal_rosbag")
else()
  find_library(RADCAL_LZ4_LIBRARY NAMES lz4 REQUIRED)
endif()

add_library(radcal_rosbag STATIC
  bag.cpp
  bag_chunk.cpp
  bag_message_reader.cpp
  bag_record.cpp
  byte_source.cpp
  chunk_decompression.cpp
  connection_table.cpp
  point_cloud2.cpp
  pose_message.cpp
  ros_message_reader.cpp)
target_link_libraries(radcal_rosbag
  PUBLIC radcal_core radcal_io
  PRIVATE BZip2::BZip2 ${RADCAL_LZ4_LIBRARY} radcal_compile_options)
