add_library(breaksim_model STATIC material.cpp tavares.cpp)
target_link_libraries(breaksim_model PUBLIC breaksim_core PRIVATE Boost::headers)
