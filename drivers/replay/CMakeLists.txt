# radcal_replay: recorded radar logs of every supported format -> one stream of RadarFrame.
add_library(radcal_replay STATIC src/radar_log.cpp)
target_include_directories(radcal_replay PUBLIC include)
target_link_libraries(radcal_replay PUBLIC radcal_core radcal_can radcal_platform PRIVATE radcal_io radcal_ti_mmwave radcal_rosbag
                                           radcal_compile_options)
