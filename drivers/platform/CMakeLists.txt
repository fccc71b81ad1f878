# radcal_platform: the pieces every driver and the daemon share: the host clocks and the clock
# seam, the stop signal that wakes a blocked poll, ppoll deadlines, the bounded hand-over queue
# between threads. Linux only.
add_library(radcal_platform STATIC)
target_sources(radcal_platform PRIVATE src/bounded_queue.cpp)
target_sources(radcal_platform PRIVATE src/clock.cpp)
target_sources(radcal_platform PRIVATE src/stop_signal.cpp)
target_sources(radcal_platform PRIVATE src/lower_envelope.cpp)
target_sources(radcal_platform PRIVATE src/arrival_clock_mapper.cpp)
target_sources(radcal_platform PRIVATE src/replay_pacer.cpp)
target_include_directories(radcal_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_platform PUBLIC radcal_core PRIVATE radcal_compile_options)
