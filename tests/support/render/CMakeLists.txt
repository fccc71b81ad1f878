# radcal_render: ray casting of textured planes for synthetic camera sequences. Only the tests and
# the benchmarks render (the product reads real images), so the library lives beside them and is
# built only with one of the two.
add_library(radcal_render STATIC src/render_scene.cpp src/renderer.cpp src/textured_plane.cpp)
target_include_directories(radcal_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(radcal_render
  PUBLIC radcal_camera radcal_sim radcal_geometry opencv_core
  PRIVATE opencv_imgproc radcal_compile_options)
