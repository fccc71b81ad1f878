# radcal_render: ray casting of textured planes for synthetic camera sequences (tests and benches).
add_library(radcal_render STATIC render_scene.cpp renderer.cpp textured_plane.cpp)
target_link_libraries(radcal_render
  PUBLIC radcal_camera radcal_sim radcal_geometry opencv_core
  PRIVATE opencv_imgproc radcal_compile_options)
