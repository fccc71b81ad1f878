# radcal_sources: every radar and camera-pose input behind one interface (QueuedSource): the
# recorded formats, the live radars (TI UART on a serial device, TI CAN through a CanTransport),
# the live camera poses (LCM, frames through visual odometry or a fiducial).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
add_library(radcal_sources STATIC)
target_sources(radcal_sources PRIVATE src/recorded_sources.cpp)
target_sources(radcal_sources PRIVATE src/live_radar_sources.cpp)
target_sources(radcal_sources PRIVATE src/frame_pose_estimator.cpp)
target_sources(radcal_sources PRIVATE src/live_pose_sources.cpp)
target_include_directories(radcal_sources PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_sources
  PUBLIC radcal_core radcal_platform radcal_replay radcal_serial radcal_ti_mmwave radcal_can
         radcal_lcm_pose radcal_camera_capture radcal_camera radcal_fiducial radcal_vo opencv_core
  PRIVATE radcal_io opencv_imgproc spdlog::spdlog radcal_compile_options)
