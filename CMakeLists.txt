cmake_minimum_required(VERSION 3.25)
project(sphns VERSION 0.1.0 DESCRIPTION "Exact neighbour search and SPH" LANGUAGES CXX)

# Tests, tools and benchmarks are built only when sphns is the top-level project (as CLI11/fmt do),
# so that add_subdirectory() users get just the library.
if(PROJECT_IS_TOP_LEVEL)
  set(_sphns_top ON)
else()
  set(_sphns_top OFF)
endif()
option(SPHNS_BUILD_TESTS "Build the test suite" ${_sphns_top})
option(SPHNS_BUILD_APPS "Build the sphns command-line program" ${_sphns_top})
option(SPHNS_BUILD_BENCH "Build the Google Benchmark programs" ${_sphns_top})
option(SPHNS_INSTALL "Generate the install target" ON)
# The Python package (python/) is built by default when sphns is top-level and pybind11 and a
# Python 3 with its development files are found (python/FindPythonForSphns.cmake).
include(python/FindPythonForSphns.cmake)
option(SPHNS_BUILD_PYTHON "Build the Python package sphns (pybind11)" ${SPHNS_PYTHON_FOUND})
option(SPHNS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# Warning flags live on a private interface target that is never exported to consumers.
add_library(sphns_warnings INTERFACE)
target_compile_options(sphns_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion)
if(SPHNS_WARNINGS_AS_ERRORS)
  target_compile_options(sphns_warnings INTERFACE -Werror)
endif()

find_package(OpenMP COMPONENTS CXX)
# Portable SIMD kernels of the search (src/search) are written with Google Highway.
find_package(hwy CONFIG REQUIRED)
# Highway targets this build leaves out: HWY_DISABLED_TARGETS, a mask of the target bits of
# hwy/detect_targets.h, for every file of this project (never for an installed package's users).
# Empty (the default): every target. The asan preset sets 6272; CI adds AVX3 (256) where the
# machine has no AVX-512 and that code could not run under the sanitizers (.ci/run).
set(SPHNS_HWY_DISABLED_TARGETS "" CACHE STRING "Highway targets left out (HWY_DISABLED_TARGETS)")
if(SPHNS_HWY_DISABLED_TARGETS)
  add_compile_definitions(HWY_DISABLED_TARGETS=${SPHNS_HWY_DISABLED_TARGETS})
endif()
# Run configurations (src/sph/run_config.cpp) are TOML files.
find_package(tomlplusplus REQUIRED)
# Numbers as text (src/io/text.cpp) and JSON summaries: header-only use, linked as build-only
# interfaces, so that neither is a dependency of the installed package.
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
# The distributed domain (include/sphns/mpi, src/mpi; docs/mpi.md) is built when MPI is found.
# SPHNS_WITH_MPI is also what the tests and examples check.
find_package(MPI COMPONENTS CXX)
option(SPHNS_WITH_MPI "Build the distributed domain sphns::mpi (needs MPI)" ${MPI_CXX_FOUND})
if(SPHNS_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "SPHNS_WITH_MPI is ON but no MPI for C++ was found (install libopenmpi-dev "
                      "and openmpi-bin, scripts/setup.sh, or configure with -DSPHNS_WITH_MPI=OFF)")
endif()
# The environment of the tests run under mpirun (tests/mpi, examples): root may run Open MPI only
# with the OMPI_ALLOW_* variables (CI runs as root); one OpenMP thread per rank, waiting
# passively, so that four ranks on two cores do not spin; no leak reports from Open MPI's own
# allocations under the asan preset (harmless elsewhere).
set(SPHNS_MPI_TEST_ENVIRONMENT
    "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
    "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;ASAN_OPTIONS=detect_leaks=0")

# The library comes in two components, each one library (see docs/design.md, "Packaging"):
#   sphns::search  the neighbour search: include/sphns/{core,search}, src/search; OpenMP, Highway
#   sphns::sph     solver, cases, files, study: the other folders; needs search and toml++
# and sphns::sphns, both; and, with SPHNS_WITH_MPI, a third:
#   sphns::mpi     the distributed domain: include/sphns/mpi, src/mpi; needs search and MPI
# The folders of each component:
set(SPHNS_SEARCH_PARTS core search)
set(SPHNS_SPH_PARTS cases io sph study)
set(SPHNS_MPI_PARTS mpi)
include(cmake/sphns_library.cmake)
# The mpi folders belong to a component even when it is not built.
sphns_check_parts(${SPHNS_SEARCH_PARTS} ${SPHNS_SPH_PARTS} ${SPHNS_MPI_PARTS})

sphns_add_library(sphns_search search ${SPHNS_SEARCH_PARTS})
# The neighbour contract compares squared distances computed exactly as squared_distance()
# writes them; fused multiply-adds would let vectorized and scalar code round differently.
# PUBLIC, because the inline squared_distance() is compiled in the users' code too.
target_compile_options(sphns_search PUBLIC -ffp-contract=off)
# PRIVATE: no public header includes Highway. sphns_search is static by default, so CMake still
# exports $<LINK_ONLY:hwy::hwy> and the package config finds hwy for the search component.
target_link_libraries(sphns_search PRIVATE hwy::hwy)
# Highway's foreach_target re-includes src/search/cell_scan.cpp by a path below src/.
target_include_directories(sphns_search PRIVATE ${PROJECT_SOURCE_DIR}/src)
# AVX3_DL (AVX-512 with VBMI2/VNNI: Ice Lake, Zen 4 and later) as a dynamic target too. Without
# it, Highway 1.0.3 refuses a -march=native build on such CPUs ("best baseline should be
# included in dynamic targets"), because its static target would be AVX3_DL.
target_compile_definitions(sphns_search PRIVATE HWY_WANT_AVX3_DL)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphns_search PUBLIC OpenMP::OpenMP_CXX)
endif()

sphns_add_library(sphns_sph sph ${SPHNS_SPH_PARTS})
target_link_libraries(sphns_sph PUBLIC sphns_search PRIVATE tomlplusplus::tomlplusplus
                      $<BUILD_INTERFACE:fmt::fmt-header-only>
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# The SIMD pair loop (src/sph/pair_loop_simd.cpp) is a Highway foreach_target file, like the
# search's cell_scan.cpp, and must round as the plain loop does: -ffp-contract=off (inherited
# from sphns_search too; stated here for that file, whose tests compare bits).
target_link_libraries(sphns_sph PRIVATE hwy::hwy)
target_include_directories(sphns_sph PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(sphns_sph PRIVATE HWY_WANT_AVX3_DL)
set_source_files_properties(src/sph/pair_loop_simd.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The version recorded in `sphns run`'s checkpoints (src/sph/run.cpp).
target_compile_definitions(sphns_sph PRIVATE SPHNS_VERSION="${PROJECT_VERSION}")

if(SPHNS_WITH_MPI)
  sphns_add_library(sphns_mpi mpi ${SPHNS_MPI_PARTS})
  # The domain needs the search; the decomposed solver (src/mpi/solver_distribution.cpp) the
  # solver.
  target_link_libraries(sphns_mpi PUBLIC sphns_search sphns_sph MPI::MPI_CXX)
  # sphns uses MPI's C interface only. Without these, <mpi.h> pulls in the deprecated C++
  # bindings (Open MPI's mpicxx.h), which do not compile under -Wall -Werror in a user's code
  # that does not treat MPI's headers as system headers.
  target_compile_definitions(sphns_mpi PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

# Everything: what the program, the tests and the benchmarks link.
add_library(sphns INTERFACE)
add_library(sphns::sphns ALIAS sphns)
target_link_libraries(sphns INTERFACE sphns_search sphns_sph)
set_target_properties(sphns PROPERTIES EXPORT_NAME sphns)

if(SPHNS_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(SPHNS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SPHNS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The library users' example programs (examples/), run by the tests.
if(SPHNS_WITH_MPI AND (SPHNS_BUILD_APPS OR SPHNS_BUILD_TESTS))
  add_subdirectory(examples)
endif()

if(SPHNS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SPHNS_INSTALL)
  # One export set and one install component per library component, so that a search-only
  # user never reads a file that names toml++ (cmake --install --component search installs
  # just the search headers, library and the package files).
  include(CMakePackageConfigHelpers)
  sphns_install_component(sphns_search search sphnsSearchTargets ${SPHNS_SEARCH_PARTS})
  sphns_install_component(sphns_sph sph sphnsSphTargets ${SPHNS_SPH_PARTS})
  install(TARGETS sphns EXPORT sphnsTargets COMPONENT sph)
  install(EXPORT sphnsTargets NAMESPACE sphns:: DESTINATION ${SPHNS_INSTALL_CMAKEDIR} COMPONENT sph)
  if(SPHNS_WITH_MPI)
    sphns_install_component(sphns_mpi mpi sphnsMpiTargets ${SPHNS_MPI_PARTS})
  endif()

  set(SPHNS_WITH_OPENMP ${OpenMP_CXX_FOUND})
  configure_package_config_file(cmake/sphnsConfig.cmake.in
    ${PROJECT_BINARY_DIR}/sphnsConfig.cmake
    INSTALL_DESTINATION ${SPHNS_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphnsConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sphnsConfig.cmake ${PROJECT_BINARY_DIR}/sphnsConfigVersion.cmake
          DESTINATION ${SPHNS_INSTALL_CMAKEDIR} COMPONENT search)
endif()
