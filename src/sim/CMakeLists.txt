add_library(breaksim_sim STATIC convex_hull.cpp lane.cpp drop.cpp)
target_link_libraries(breaksim_sim PUBLIC breaksim_model breaksim_fragmenter Threads::Threads PRIVATE PkgConfig::BULLET)
