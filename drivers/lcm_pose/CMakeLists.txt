# radcal_lcm_pose: live external egomotion over LCM. radcal.pose_t (msgs/lcm/radcal/pose_t.lcm)
# is compiled to C++ by lcm-gen at build time; the generated header is never checked in.
find_package(PkgConfig REQUIRED)
# GLOBAL: the test types made with radcal_lcm_cpp_types() in tests/ link it too.
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET GLOBAL lcm)
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
find_package(Threads REQUIRED)

# radcal_lcm_cpp_types(<target> <lcm files...>)
# An INTERFACE target whose consumers see the lcm-gen C++ headers of the given types (as system
# headers: generated code is not held to radcal's warnings) and build after they are generated.
function(radcal_lcm_cpp_types target)
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/${target}_lcmtypes)
  set(headers)
  foreach(lcm_file IN LISTS ARGN)
    # The package is the folder name: radcal/pose_t.lcm declares `package radcal;`.
    get_filename_component(type_name ${lcm_file} NAME_WE)
    get_filename_component(package_dir ${lcm_file} DIRECTORY)
    get_filename_component(package ${package_dir} NAME)
    set(header ${out_dir}/${package}/${type_name}.hpp)
    add_custom_command(
      OUTPUT ${header}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
      COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-std c++11 --cpp-hpath ${out_dir} ${lcm_file}
      DEPENDS ${lcm_file}
      COMMENT "lcm-gen ${package}.${type_name}"
      VERBATIM)
    list(APPEND headers ${header})
  endforeach()
  add_custom_target(${target}_generate DEPENDS ${headers})
  add_library(${target} INTERFACE)
  target_include_directories(${target} SYSTEM INTERFACE ${out_dir})
  target_link_libraries(${target} INTERFACE PkgConfig::LCM)
  add_dependencies(${target} ${target}_generate)
endfunction()

radcal_lcm_cpp_types(radcal_lcm_types ${PROJECT_SOURCE_DIR}/msgs/lcm/radcal/pose_t.lcm)

add_library(radcal_lcm_pose STATIC
  src/lcm_bus.cpp
  src/pose_message.cpp
  src/pose_publisher.cpp
  src/pose_subscriber.cpp
  src/pose_validator.cpp)
target_include_directories(radcal_lcm_pose PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_lcm_pose
  PUBLIC radcal_core radcal_platform radcal_lcm_types PkgConfig::LCM Eigen3::Eigen Threads::Threads
  PRIVATE spdlog::spdlog radcal_compile_options)
