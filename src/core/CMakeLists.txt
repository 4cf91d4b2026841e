add_library(breaksim_core STATIC units.cpp geometry.cpp size_distribution.cpp output_dir.cpp text.cpp statistics.cpp)
target_include_directories(breaksim_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breaksim_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE Boost::headers)
