# The Python module: breaksim/ (pure Python API) + breaksim/_breaksim (pybind11 extension),
# assembled in ${CMAKE_BINARY_DIR}/python so that `PYTHONPATH=build/python python3` imports it.
set(BREAKSIM_PY_DIR ${CMAKE_BINARY_DIR}/python/breaksim)
# NO_EXTRAS: no link-time optimisation, so the module runs the same machine code as the libraries
# (and builds faster).
pybind11_add_module(_breaksim NO_EXTRAS module.cpp results.cpp studies.cpp)
target_link_libraries(_breaksim PRIVATE breaksim_study breaksim_scene breaksim_sim breaksim_fragmenter breaksim_model breaksim_core tomlplusplus::tomlplusplus)
set_target_properties(_breaksim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BREAKSIM_PY_DIR})
# Static libraries linked into a shared module must be position-independent.
foreach(lib breaksim_study breaksim_scene breaksim_sim breaksim_fragmenter breaksim_model breaksim_core)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
file(GLOB BREAKSIM_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/breaksim/*.py)
set(copied)
foreach(f ${BREAKSIM_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${BREAKSIM_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${BREAKSIM_PY_DIR}/${name}
                     DEPENDS ${f} COMMENT "python: ${name}")
  list(APPEND copied ${BREAKSIM_PY_DIR}/${name})
endforeach()
add_custom_target(breaksim_python ALL DEPENDS ${copied} _breaksim)
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/python ${CMAKE_BINARY_DIR}/tests/python)
