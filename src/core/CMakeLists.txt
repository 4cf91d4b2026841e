add_library(breaksim_core STATIC units.cpp geometry.cpp size_distribution.cpp output_dir.cpp text.cpp statistics.cpp)
# One include root for every module ("module/header.hpp"). Headers under src/<module>/internal/
# belong to that module alone: tests/layering.cmake fails the suite if another module (or
# another module's tests) includes one, or if an include points against the module order.
target_include_directories(breaksim_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breaksim_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE Boost::headers)
