# The Python package `galileo` (docs/python.md): the extension galileo._core (pybind11) and
# the pure-Python modules beside it, laid out in <build>/python/galileo as installed, so that
# PYTHONPATH=<build>/python imports it without installing.
set(GALILEO_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/galileo)
pybind11_add_module(galileo_python MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(galileo_python PRIVATE galileo_core)
# galileo.mpc: scenarios run as `galileo mpc` runs them, where the build has MuJoCo.
if(TARGET galileo_sim)
  target_link_libraries(galileo_python PRIVATE galileo_sim)
  target_compile_definitions(galileo_python PRIVATE GALILEO_HAVE_MPC=1)
endif()
galileo_warnings(galileo_python)
# The extension finds libgalileo_core (and through it the plugins) from either tree.
file(RELATIVE_PATH to_lib_build ${GALILEO_PYTHON_DIR} ${PROJECT_BINARY_DIR}/lib)
set(GALILEO_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/galileo)
file(RELATIVE_PATH to_lib_install /${GALILEO_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(galileo_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${GALILEO_PYTHON_DIR}
  BUILD_RPATH "$ORIGIN/${to_lib_build}"
  INSTALL_RPATH "$ORIGIN/${to_lib_install}")

set(GALILEO_PYTHON_SOURCES __init__.py _core.pyi mpc.py problem.py result.py py.typed)
set(copied)
foreach(f ${GALILEO_PYTHON_SOURCES})
  add_custom_command(OUTPUT ${GALILEO_PYTHON_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/galileo/${f} ${GALILEO_PYTHON_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/galileo/${f})
  list(APPEND copied ${GALILEO_PYTHON_DIR}/${f})
  install(FILES galileo/${f} DESTINATION ${GALILEO_PYTHON_INSTALL_DIR})
endforeach()
add_custom_target(galileo_python_sources ALL DEPENDS ${copied})
add_dependencies(galileo_python galileo_python_sources)
install(TARGETS galileo_python LIBRARY DESTINATION ${GALILEO_PYTHON_INSTALL_DIR})
