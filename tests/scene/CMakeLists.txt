breaksim_test(test_scene test_materials.cpp test_mesh.cpp)
target_link_libraries(test_scene PRIVATE breaksim_scene)
