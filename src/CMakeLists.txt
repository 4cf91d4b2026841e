# Dependencies point one way: cli -> scene -> sim -> {model, fragmenter} -> core; render -> core.
add_library(breaksim_core STATIC
  core/units.cpp core/geometry.cpp core/size_distribution.cpp core/output_dir.cpp)
target_include_directories(breaksim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(breaksim_core PUBLIC Eigen3::Eigen PRIVATE Boost::headers)

add_library(breaksim_model STATIC model/material.cpp model/tavares.cpp)
target_link_libraries(breaksim_model PUBLIC breaksim_core PRIVATE Boost::headers)

add_library(breaksim_scene STATIC scene/toml_reader.cpp scene/materials.cpp)
target_link_libraries(breaksim_scene PUBLIC breaksim_model tomlplusplus::tomlplusplus)
target_compile_definitions(breaksim_scene PRIVATE BREAKSIM_ASSETS_DIR="${BREAKSIM_ASSETS_DIR}")

add_executable(breaksim cli/main.cpp cli/cmd_model.cpp)
target_link_libraries(breaksim PRIVATE breaksim_scene CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(breaksim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
