# radcal_sources: every radar and camera-pose input behind one interface (QueuedSource): the
# recorded formats, and the live drivers as they are wired in.
add_library(radcal_sources STATIC)
target_sources(radcal_sources PRIVATE src/recorded_sources.cpp)
target_include_directories(radcal_sources PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_sources
  PUBLIC radcal_core radcal_platform radcal_replay
  PRIVATE radcal_io spdlog::spdlog radcal_compile_options)
