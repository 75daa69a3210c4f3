# The Python package's tests (pytest, Debian python3-pytest) against the build tree's package,
# and an install of it into a scratch prefix. pytest exits with 5 when it collects no test: any
# non-zero status fails the CTest test, so an empty collection is a failure too.

# The tools package (tools/sphns_tools: plotting and validation) has its own tests
# (tools/tests); they need no sphns package and run with Debian's python3 (numpy, matplotlib,
# pytest).
find_program(SPHNS_TOOLS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SPHNS_TOOLS_PYTHON3)
  add_test(NAME python.tools
    COMMAND ${CMAKE_COMMAND} -E env PYTHONDONTWRITEBYTECODE=1
            ${SPHNS_TOOLS_PYTHON3} -m pytest -q -p no:cacheprovider
            ${PROJECT_SOURCE_DIR}/tools/tests)
  set_tests_properties(python.tools PROPERTIES LABELS "python" TIMEOUT 300)
endif()

if(NOT TARGET sphns_python)
  message(STATUS "sphns: the Python package is not built (SPHNS_BUILD_PYTHON OFF); no Python tests")
  return()
endif()

get_target_property(_package_dir sphns_python LIBRARY_OUTPUT_DIRECTORY)
get_filename_component(_python_path ${_package_dir} DIRECTORY)
add_test(NAME python.pytest
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${_python_path} PYTHONDONTWRITEBYTECODE=1
          ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
# SPHNS_CLI: the program, whose options test_option_table.py checks against the option table.
set_tests_properties(python.pytest PROPERTIES
  LABELS "python" TIMEOUT 900
  ENVIRONMENT "OMP_WAIT_POLICY=passive;SPHNS_CLI=$<TARGET_FILE:sphns_cli>")

if(SPHNS_INSTALL)
  add_test(NAME python.install
    COMMAND ${CMAKE_COMMAND}
      "-DSPHNS_BINARY_DIR=${PROJECT_BINARY_DIR}"
      "-DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install"
      "-DSITE_DIR=${SPHNS_PYTHON_INSTALL_DIR}"
      "-DPYTHON=${Python3_EXECUTABLE}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install.cmake)
  set_tests_properties(python.install PROPERTIES LABELS "python" TIMEOUT 300)
endif()
