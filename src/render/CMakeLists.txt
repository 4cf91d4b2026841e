# The off-screen renderer (owns OSMesa and libpng): depends on core only.
add_library(breaksim_render STATIC
  settings.cpp scene_builder.cpp image.cpp png_io.cpp gl_backend.cpp frame_writer.cpp demo_scene.cpp)
target_include_directories(breaksim_render PRIVATE ${OPENGL_INCLUDE_DIR})
target_link_libraries(breaksim_render PUBLIC breaksim_core PRIVATE PkgConfig::OSMESA PNG::PNG Threads::Threads)
# GCC 12 at -O1 with the sanitizers reports -Wmaybe-uninitialized inside libstdc++'s <regex>
# (std::function in regex_automaton.h), a false positive of the instrumented build only.
if(BREAKSIM_SANITIZE)
  set_source_files_properties(frame_writer.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
