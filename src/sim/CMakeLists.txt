add_library(breaksim_sim STATIC convex_hull.cpp)
target_link_libraries(breaksim_sim PUBLIC breaksim_model PRIVATE PkgConfig::BULLET)
