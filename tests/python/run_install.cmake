# Driver of the python.install test (cmake -P): installs the `python` component of the build
# into PREFIX, then imports sphns with PYTHONPATH=PREFIX/SITE_DIR from outside the source and
# build trees, and checks that it is the installed copy, with its stubs, that searches.
cmake_minimum_required(VERSION 3.25)

file(REMOVE_RECURSE "${PREFIX}")
execute_process(
  COMMAND ${CMAKE_COMMAND} --install "${SPHNS_BINARY_DIR}" --component python --prefix "${PREFIX}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "python.install: cmake --install failed (${rc}):\n${out}")
endif()

set(site "${PREFIX}/${SITE_DIR}")
set(check [=[
import pathlib, sys
import numpy as np
import sphns
package = pathlib.Path(sphns.__file__).resolve().parent
assert package == pathlib.Path(sys.argv[1]).resolve() / "sphns", package
assert (package / "_sphns.pyi").is_file() and (package / "py.typed").is_file()
offsets, indices = sphns.neighbours(np.array([[0.0, 0.0], [0.5, 0.0], [2.0, 0.0]]), 1.0)
assert offsets.tolist() == [0, 1, 2, 2] and indices.tolist() == [1, 0], (offsets, indices)
print("python.install: sphns", sphns.__version__, "from", package)
]=])
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${site}" PYTHONDONTWRITEBYTECODE=1
          ${PYTHON} -c "${check}" "${site}"
  WORKING_DIRECTORY "${PREFIX}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "python.install: importing the installed package failed (${rc})")
endif()
