breaksim_test(test_parallel TIMEOUT 60 test_codec.cpp)
target_link_libraries(test_parallel PRIVATE breaksim_parallel breaksim_scene)

# mpirun of the executable; every test skips itself (with the reason) in a build without MPI.
breaksim_test(test_mpi_cli TIMEOUT 300 test_mpi_cli.cpp)
target_link_libraries(test_mpi_cli PRIVATE nlohmann_json::nlohmann_json)
if(BREAKSIM_WITH_MPI)
  target_compile_definitions(test_mpi_cli PRIVATE BREAKSIM_WITH_MPI=1 BREAKSIM_MPIEXEC="${BREAKSIM_MPIEXEC}")
else()
  target_compile_definitions(test_mpi_cli PRIVATE BREAKSIM_WITH_MPI=0 BREAKSIM_MPIEXEC="mpirun")
endif()
target_compile_definitions(test_mpi_cli PRIVATE BREAKSIM_EXE="$<TARGET_FILE:breaksim>")
add_dependencies(test_mpi_cli breaksim)
