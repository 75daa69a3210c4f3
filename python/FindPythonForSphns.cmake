# Finds the interpreter and pybind11 for the Python package; sets SPHNS_PYTHON_FOUND.
#
# The interpreter defaults to Debian's /usr/bin/python3, which has the Debian packages NumPy,
# SciPy and pytest: a `python3` earlier on PATH (pyenv, conda) may lack them. Pass
# -DPython3_EXECUTABLE=... to use another one (setup.py passes the interpreter running pip).
set(SPHNS_PYTHON_FOUND OFF)
if(NOT PROJECT_IS_TOP_LEVEL AND NOT SPHNS_BUILD_PYTHON)
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the sphns package")
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  # Found after Python3, pybind11 uses FindPython's targets (its "new" mode).
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(SPHNS_PYTHON_FOUND ON)
  message(STATUS "sphns: ${Python3_EXECUTABLE} and pybind11 ${pybind11_VERSION} found: the Python "
                 "package can be built (SPHNS_BUILD_PYTHON)")
elseif(PROJECT_IS_TOP_LEVEL)
  message(STATUS "sphns: Python 3 development files or pybind11 not found; no Python package")
endif()
