find_package(GTest REQUIRED)
include(GoogleTest)

# Every #include of src/, include/ and python/src runs down the layers (cmake/layers.cmake).
add_test(NAME layers.includes
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
# The check itself refuses an upward include and a ../ include (tests/cmake/layers_fixture).
add_test(NAME layers.check_refuses
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake/layers_fixture
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layers.check_refuses PROPERTIES PASS_REGULAR_EXPRESSION
  "upward.hpp: \"sphns/sph/solver.hpp\" is layer sph, which search may not use.*relative.cpp: \"../search/private.hpp\" reaches another folder")

# One folder per part of the project; each adds its own test executables:
#   search   neighbour-search conformance
#   cases    shapes, the lattice fill, STL files and closed meshes
#   cli      the sphns program
#   io       output files: atomic replacement, line appending, number formatting
#   consumer find_package(sphns) against an install
#   sph      kernels, solver, validation
#   study    the sensitivity study `sphns study`
#   python   the Python package (pytest), when it is built
#   mpi      the distributed domain under mpirun, when SPHNS_WITH_MPI is on
# A developer working on one part may configure with -DSPHNS_TEST_FOLDERS=search.
# Under the sanitizers (CI's second pass, the asan preset: ~10x slower) the end-to-end tests
# run shorter or fewer cases; the folders test SPHNS_TESTS_SANITIZED.
if(CMAKE_CXX_FLAGS MATCHES "fsanitize")
  set(SPHNS_TESTS_SANITIZED ON)
else()
  set(SPHNS_TESTS_SANITIZED OFF)
endif()
# Registers the GoogleTest cases of `target` with CTest. In a plain build each case is one CTest
# test (gtest_discover_tests), so a run can pick or leave out cases by name. Under the sanitizers
# a process start costs ~0.25 s (relocations, and the leak check at exit) against ~0.02 s, and
# there are ~600 cases: there the cases run in SHARDS processes (GoogleTest's sharding,
# round-robin over the cases), without the cases matching SANITIZED_EXCLUDE (a gtest filter).
# The shards get a CTest COST of 100, so that a fresh build (no cost data yet) starts them
# before the short tests, instead of ending the pass with one long shard on one core.
#   sphns_gtests(target [SHARDS n] [TIMEOUT s] [SANITIZED_EXCLUDE pattern] [ENVIRONMENT v...])
function(sphns_gtests target)
  cmake_parse_arguments(arg "" "SHARDS;TIMEOUT;SANITIZED_EXCLUDE" "ENVIRONMENT" ${ARGN})
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 600)
  endif()
  set(properties TIMEOUT ${arg_TIMEOUT})
  if(arg_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${arg_ENVIRONMENT}")
  endif()
  if(NOT SPHNS_TESTS_SANITIZED)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
    return()
  endif()
  if(NOT arg_SHARDS)
    set(arg_SHARDS 1)
  endif()
  set(filter)
  if(arg_SANITIZED_EXCLUDE)
    set(filter "--gtest_filter=-${arg_SANITIZED_EXCLUDE}")
  endif()
  math(EXPR last "${arg_SHARDS} - 1")
  foreach(i RANGE ${last})
    set(name ${target}.shard${i}of${arg_SHARDS})
    add_test(NAME ${name} COMMAND ${target} ${filter})
    set_tests_properties(${name} PROPERTIES TIMEOUT ${arg_TIMEOUT} COST 100 ENVIRONMENT
      "${arg_ENVIRONMENT};GTEST_TOTAL_SHARDS=${arg_SHARDS};GTEST_SHARD_INDEX=${i}")
  endforeach()
endfunction()

set(SPHNS_TEST_FOLDERS search cases cli io consumer sph study python mpi CACHE STRING
    "Test folders to build")
get_property(base_options DIRECTORY PROPERTY COMPILE_OPTIONS)
foreach(folder IN LISTS SPHNS_TEST_FOLDERS)
  # Under the sanitizers the test sources compile at -O0 (the library keeps the preset's -O1),
  # in half the time (41 -> 18.5 s for one file), except search's: its oracles (brute force
  # over every pair) are most of its run time, which -O0 nearly doubled (245 -> 417 s for the
  # whole sanitizer pass). The other folders' run time is the library's.
  if(SPHNS_TESTS_SANITIZED AND NOT folder STREQUAL "search")
    set_property(DIRECTORY PROPERTY COMPILE_OPTIONS ${base_options} -O0)
  else()
    set_property(DIRECTORY PROPERTY COMPILE_OPTIONS "${base_options}")
  endif()
  add_subdirectory(${folder})
endforeach()
