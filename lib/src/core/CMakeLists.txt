# radcal_core: time, error channel; everything else in lib/ depends on it.
add_library(radcal_core STATIC result.cpp)
target_include_directories(radcal_core PUBLIC ${PROJECT_SOURCE_DIR}/lib/include)
target_link_libraries(radcal_core PUBLIC Eigen3::Eigen PRIVATE radcal_compile_options)
