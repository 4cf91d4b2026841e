breaksim_test(test_report TIMEOUT 30 test_plot.cpp)
target_link_libraries(test_report PRIVATE breaksim_report PNG::PNG)
