add_library(breaksim_sim STATIC settings.cpp convex_hull.cpp contact_event.cpp lane.cpp drop.cpp)
# SimSettings carries the fragmenter's settings (fragmenter/settings.hpp, no Voro++ in it), so
# the fragmenter is PUBLIC; fragment() itself is called inside lane.cpp only.
target_link_libraries(breaksim_sim PUBLIC breaksim_model breaksim_fragmenter Threads::Threads PRIVATE PkgConfig::BULLET)
