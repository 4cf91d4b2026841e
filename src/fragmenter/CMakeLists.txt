# The fragmenter (owns Voro++, linked PRIVATE: no Voro++ type in a header, internal ones included).
# fragment() is split along its seams: setup, caps (plane cuts), plan, levels (coarse and fine
# power cells over tessellation), output; settings.cpp is the field table of FragmenterSettings.
add_library(breaksim_fragmenter STATIC fragmenter.cpp region.cpp settings.cpp setup.cpp plan.cpp tessellation.cpp caps.cpp
                                       levels.cpp output.cpp)
target_link_libraries(breaksim_fragmenter PUBLIC breaksim_core PRIVATE voro)
