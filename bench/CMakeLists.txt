# benchmarks (Google Benchmark; build in Release for meaningful numbers)
add_executable(radcal_spline_bench spline_bench.cpp)
target_link_libraries(radcal_spline_bench PRIVATE radcal_spline benchmark::benchmark_main
                                                  radcal_compile_options)

add_executable(radcal_ti_uart_bench ti_uart_bench.cpp)
target_link_libraries(radcal_ti_uart_bench PRIVATE radcal_ti_mmwave radcal_io benchmark::benchmark_main
                                                   radcal_compile_options)
target_compile_definitions(radcal_ti_uart_bench PRIVATE
  RADCAL_SHARED_DATA_DIR="${RADCAL_TEST_DATA_DIR}")

add_executable(radcal_ego_velocity_bench ego_velocity_bench.cpp)
target_link_libraries(radcal_ego_velocity_bench PRIVATE radcal_radar radcal_sim
                                                        benchmark::benchmark_main
                                                        radcal_compile_options)

add_executable(radcal_ti_can_bench ti_can_bench.cpp)
target_link_libraries(radcal_ti_can_bench PRIVATE radcal_can benchmark::benchmark_main
                                                  radcal_compile_options)

add_executable(radcal_batch_calibration_bench batch_calibration_bench.cpp)
target_link_libraries(radcal_batch_calibration_bench PRIVATE radcal_calib radcal_sim
                                                             benchmark::benchmark_main
                                                             radcal_compile_options)

find_package(Threads REQUIRED)
# Not a Google Benchmark: the accuracy study of docs/accuracy.md (thesis protocol, CRB, NEES).
add_executable(radcal_calibration_accuracy_bench calibration_accuracy_bench.cpp)
target_link_libraries(radcal_calibration_accuracy_bench PRIVATE radcal_calib radcal_radar radcal_sim
                                                                Threads::Threads
                                                                radcal_compile_options)

add_executable(radcal_render_bench render_bench.cpp)
target_link_libraries(radcal_render_bench PRIVATE radcal_render benchmark::benchmark_main
                                                  radcal_compile_options)

add_executable(radcal_vo_bench vo_bench.cpp)
target_link_libraries(radcal_vo_bench PRIVATE radcal_vo radcal_render radcal_sim
                                              benchmark::benchmark_main radcal_compile_options)

add_executable(radcal_fiducial_bench fiducial_bench.cpp)
target_link_libraries(radcal_fiducial_bench PRIVATE radcal_fiducial radcal_render
                                                    benchmark::benchmark_main
                                                    radcal_compile_options)

add_executable(radcal_sliding_window_bench sliding_window_bench.cpp)
target_link_libraries(radcal_sliding_window_bench PRIVATE radcal_online radcal_sim
                                                          benchmark::benchmark_main
                                                          radcal_compile_options)

add_executable(radcal_scenario_bench scenario_bench.cpp)
target_link_libraries(radcal_scenario_bench PRIVATE radcal_sim benchmark::benchmark_main
                                                    radcal_compile_options)

add_executable(radcal_closed_form_bench closed_form_bench.cpp)
target_link_libraries(radcal_closed_form_bench PRIVATE radcal_calib radcal_radar radcal_sim
                                                       benchmark::benchmark_main
                                                       radcal_compile_options)
