breaksim_test(test_model TIMEOUT 30 test_tavares.cpp)
target_link_libraries(test_model PRIVATE breaksim_model)
