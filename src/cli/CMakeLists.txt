add_executable(breaksim main.cpp cmd_model.cpp cmd_drop.cpp drop_report.cpp cmd_fragment.cpp cmd_validate.cpp validation.cpp cmd_study.cpp)
target_link_libraries(breaksim PRIVATE breaksim_scene breaksim_fragmenter breaksim_report Boost::headers CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(breaksim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
