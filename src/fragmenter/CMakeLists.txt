# The fragmenter (owns Voro++, linked PRIVATE: no Voro++ type in a header).
add_library(breaksim_fragmenter STATIC fragmenter.cpp region.cpp)
target_link_libraries(breaksim_fragmenter PUBLIC breaksim_core PRIVATE voro)
