# The off-screen renderer (owns OSMesa and libpng): depends on core only.
add_library(breaksim_render STATIC
  settings.cpp scene_builder.cpp image.cpp png_io.cpp gl_backend.cpp frame_writer.cpp demo_scene.cpp)
target_include_directories(breaksim_render PRIVATE ${OPENGL_INCLUDE_DIR})
target_link_libraries(breaksim_render PUBLIC breaksim_core PRIVATE PkgConfig::OSMESA PNG::PNG Threads::Threads)
