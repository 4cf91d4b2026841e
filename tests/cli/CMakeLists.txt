breaksim_test(test_cli TIMEOUT 60 test_cli.cpp)
target_compile_definitions(test_cli PRIVATE BREAKSIM_EXE="$<TARGET_FILE:breaksim>")
add_dependencies(test_cli breaksim)

# The bad-input corpus: one gtest running every case of bad_inputs.tsv through the executable.
breaksim_test(test_bad_inputs TIMEOUT 300 test_bad_inputs.cpp)
target_compile_definitions(test_bad_inputs PRIVATE BREAKSIM_EXE="$<TARGET_FILE:breaksim>"
  BREAKSIM_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.tsv" BREAKSIM_ASSETS="${BREAKSIM_ASSETS_DIR}")
add_dependencies(test_bad_inputs breaksim)
