# benchmarks (Google Benchmark; build in Release for meaningful numbers)
add_executable(radcal_spline_bench spline_bench.cpp)
target_link_libraries(radcal_spline_bench PRIVATE radcal_spline benchmark::benchmark_main
                                                  radcal_compile_options)
