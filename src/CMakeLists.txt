# Dependencies point one way: cli -> study -> {scene, parallel} -> sim -> {model, fragmenter} -> core; render -> core.
# Each module has its own CMakeLists.txt; third-party engine libraries are linked PRIVATE.
add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(fragmenter)
add_subdirectory(sim)
add_subdirectory(parallel)
add_subdirectory(scene)
add_subdirectory(study)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(cli)
