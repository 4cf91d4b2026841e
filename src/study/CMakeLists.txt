# Experiments and their statistics (validation, progeny distribution, repeated impacts, the
# settings study, the fragmenter study): between scene and cli, no files written here.
add_library(breaksim_study STATIC validation.cpp progeny.cpp repeated.cpp settings_study.cpp fragment_study.cpp)
target_link_libraries(breaksim_study PUBLIC breaksim_scene breaksim_sim breaksim_fragmenter PRIVATE Boost::headers)
