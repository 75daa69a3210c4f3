# The Python package sphns (docs/python.md): the extension sphns._sphns (pybind11) and the
# pure-Python files, laid out in <build>/python/sphns so that PYTHONPATH=<build>/python imports
# the package straight from the build tree.
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(SPHNS_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/sphns)
set(SPHNS_PYTHON_FILES __init__.py _sphns.pyi py.typed)

# NO_EXTRAS: no link-time optimization or stripping (the library is not LTO-compiled, and the
# 2-core builds stay short).
pybind11_add_module(sphns_python MODULE NO_EXTRAS src/module.cpp src/convert.cpp src/keywords.cpp
                    src/options.cpp src/search_object.cpp src/point_sets.cpp
                    src/point_sets_object.cpp)
set_target_properties(sphns_python PROPERTIES
  OUTPUT_NAME _sphns
  LIBRARY_OUTPUT_DIRECTORY ${SPHNS_PYTHON_PACKAGE_DIR})
# The extension binds the search only (include/sphns/{core,search}): no solver, no toml++.
target_link_libraries(sphns_python PRIVATE sphns::search sphns_warnings)

set(_copied "")
foreach(file IN LISTS SPHNS_PYTHON_FILES)
  add_custom_command(OUTPUT ${SPHNS_PYTHON_PACKAGE_DIR}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sphns/${file}
            ${SPHNS_PYTHON_PACKAGE_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sphns/${file})
  list(APPEND _copied ${SPHNS_PYTHON_PACKAGE_DIR}/${file})
endforeach()
add_custom_target(sphns_python_files ALL DEPENDS ${_copied})
add_dependencies(sphns_python sphns_python_files)

if(SPHNS_INSTALL)
  # The interpreter's site-packages, relative to the install prefix (python/site_dir.py):
  # lib/python3.X/dist-packages on Debian for prefix /usr/local, which Debian's python3 has
  # on sys.path.
  execute_process(
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/site_dir.py ${CMAKE_INSTALL_PREFIX}
    OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(SPHNS_PYTHON_INSTALL_DIR ${_site} CACHE STRING
      "Where the Python package is installed, relative to the install prefix")
  install(TARGETS sphns_python LIBRARY DESTINATION ${SPHNS_PYTHON_INSTALL_DIR}/sphns
          COMPONENT python)
  list(TRANSFORM SPHNS_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/sphns/
       OUTPUT_VARIABLE _sources)
  install(FILES ${_sources} DESTINATION ${SPHNS_PYTHON_INSTALL_DIR}/sphns COMPONENT python)
endif()
