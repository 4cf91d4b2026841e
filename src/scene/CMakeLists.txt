add_library(breaksim_scene STATIC toml_reader.cpp materials.cpp mesh.cpp drop_scene.cpp vtk_output.cpp fragment_job.cpp
                                  fragmenter_settings.cpp)
# toml++ stays inside (scene/internal/toml_reader.hpp): no public header of scene includes it.
target_link_libraries(breaksim_scene PUBLIC breaksim_sim breaksim_model PRIVATE tomlplusplus::tomlplusplus assimp::assimp)
target_compile_definitions(breaksim_scene PRIVATE BREAKSIM_ASSETS_DIR="${BREAKSIM_ASSETS_DIR}")
