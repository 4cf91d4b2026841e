add_library(breaksim_scene STATIC toml_reader.cpp materials.cpp mesh.cpp drop_scene.cpp vtk_output.cpp fragment_job.cpp)
target_link_libraries(breaksim_scene PUBLIC breaksim_sim breaksim_model tomlplusplus::tomlplusplus PRIVATE assimp::assimp)
target_compile_definitions(breaksim_scene PRIVATE BREAKSIM_ASSETS_DIR="${BREAKSIM_ASSETS_DIR}")
