breaksim_test(test_scene TIMEOUT 30 test_materials.cpp test_mesh.cpp test_scene_io.cpp)
target_link_libraries(test_scene PRIVATE breaksim_scene)
