add_library(breaksim_sim STATIC settings.cpp convex_hull.cpp contact_event.cpp lane.cpp drop.cpp)
# The fragmenter is used inside lane.cpp only (no sim header includes it): PRIVATE.
target_link_libraries(breaksim_sim PUBLIC breaksim_model Threads::Threads PRIVATE breaksim_fragmenter PkgConfig::BULLET)
