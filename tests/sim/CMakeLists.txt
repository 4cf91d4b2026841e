breaksim_test(test_sim test_convex_hull.cpp)
target_link_libraries(test_sim PRIVATE breaksim_sim)
