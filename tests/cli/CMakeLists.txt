breaksim_test(test_cli test_cli.cpp)
target_compile_definitions(test_cli PRIVATE BREAKSIM_EXE="$<TARGET_FILE:breaksim>")
add_dependencies(test_cli breaksim)
