# MPI ranks for the lanes of sim::run_drops. The only module that includes mpi.h (ranks.cpp);
# codec.cpp (the messages' encoding) has no MPI and is always built and tested.
add_library(breaksim_parallel STATIC codec.cpp ranks.cpp)
target_link_libraries(breaksim_parallel PUBLIC breaksim_sim PRIVATE nlohmann_json::nlohmann_json)
if(BREAKSIM_WITH_MPI)
  target_compile_definitions(breaksim_parallel PRIVATE BREAKSIM_HAVE_MPI)
  target_link_libraries(breaksim_parallel PRIVATE MPI::MPI_CXX)
endif()
