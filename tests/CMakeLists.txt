find_package(GTest REQUIRED)
include(GoogleTest)

# One folder per part of the project; each adds its own test executables:
#   search   neighbour-search conformance (issues 2, 5)
#   cli      the sphns program (issues 2, 3)
#   io       output files: atomic replacement, line appending, number formatting (issue 11)
#   consumer find_package(sphns) against an install
#   sph      kernels, solver, validation (issue 3)
#   study    the sensitivity study `sphns study` (issue 4)
#   python   the Python package (pytest; issue 10), when it is built
#   mpi      the distributed domain under mpirun (issue 13), when SPHNS_WITH_MPI is on
# A developer working on one part may configure with -DSPHNS_TEST_FOLDERS=search.
# Under the sanitizers (CI's second pass, the asan preset: ~10x slower) the end-to-end tests
# run shorter or fewer cases; the folders test SPHNS_TESTS_SANITIZED.
if(CMAKE_CXX_FLAGS MATCHES "fsanitize")
  set(SPHNS_TESTS_SANITIZED ON)
else()
  set(SPHNS_TESTS_SANITIZED OFF)
endif()
set(SPHNS_TEST_FOLDERS search cli io consumer sph study python mpi CACHE STRING "Test folders to build")
foreach(folder IN LISTS SPHNS_TEST_FOLDERS)
  add_subdirectory(${folder})
endforeach()
