cmake_minimum_required(VERSION 3.25)
project(sphns VERSION 0.1.0 DESCRIPTION "Exact neighbour search and SPH" LANGUAGES CXX)

# The neighbour search alone (docs/building.md, "The search alone"): sphns::core, sphns::search
# and, when MPI is found, sphns::mpi are built and installed, and none of the solver's
# dependencies (toml++, fmt, nlohmann-json, CLI11) is looked for; no solver, program, tests or
# benchmarks. core leaves out its fmt-based parts (SPHNS_CORE_FMT_PARTS below), which only the
# solver and the program use.
option(SPHNS_SEARCH_ONLY "Build and install only the neighbour search (core, search, mpi)" OFF)

# Tests, tools and benchmarks are built only when sphns is the top-level project (as CLI11/fmt do),
# so that add_subdirectory() users get just the library.
if(PROJECT_IS_TOP_LEVEL AND NOT SPHNS_SEARCH_ONLY)
  set(_sphns_top ON)
else()
  set(_sphns_top OFF)
endif()
option(SPHNS_BUILD_TESTS "Build the test suite" ${_sphns_top})
option(SPHNS_BUILD_APPS "Build the sphns command-line program" ${_sphns_top})
option(SPHNS_BUILD_BENCH "Build the Google Benchmark programs" ${_sphns_top})
option(SPHNS_INSTALL "Generate the install target" ON)
# The Python package (python/) is built by default when sphns is top-level and pybind11 and a
# Python 3 with its development files are found (python/FindPythonForSphns.cmake). It binds the
# search alone, so SPHNS_SEARCH_ONLY builds it too when asked to (it looks for nothing by
# default there).
if(SPHNS_SEARCH_ONLY AND NOT SPHNS_BUILD_PYTHON)
  set(SPHNS_PYTHON_FOUND OFF)
else()
  include(python/FindPythonForSphns.cmake)
endif()
option(SPHNS_BUILD_PYTHON "Build the Python package sphns (pybind11)" ${SPHNS_PYTHON_FOUND})
if(SPHNS_SEARCH_ONLY)
  foreach(_sphns_part IN ITEMS SPHNS_BUILD_TESTS SPHNS_BUILD_APPS SPHNS_BUILD_BENCH)
    if(${_sphns_part})
      message(FATAL_ERROR "${_sphns_part} needs the solver, which SPHNS_SEARCH_ONLY leaves out: "
                          "configure with -D${_sphns_part}=OFF, or without SPHNS_SEARCH_ONLY")
    endif()
  endforeach()
endif()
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
# The build's own compile options, never exported: -ffp-contract=off and OpenMP for every source
# of the project. The neighbour contract compares squared distances computed exactly as
# squared_distance() writes them; fused multiply-adds would let vectorized and scalar code round
# differently, and the solver's pair loops (plain and SIMD) must round as the search and each
# other do. Every layer compiles with it (sphns_add_layer, PRIVATE); the project's own programs,
# tests, examples, benchmarks and Python module get it through sphns_search (a BUILD_INTERFACE
# usage requirement, when sphns is the top-level project). An installed package's users get
# neither flag: they link the OpenMP runtime the static libraries need ($<LINK_ONLY:...>), and
# code of theirs that must round as the search does compiles with -ffp-contract=off itself
# (docs/design.md, "The neighbour contract").
add_library(sphns_build_options INTERFACE)
target_compile_options(sphns_build_options INTERFACE -ffp-contract=off)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphns_build_options INTERFACE OpenMP::OpenMP_CXX)
endif()
# Portable SIMD kernels of the search (src/search) and the solver's pair loop (src/sph) are
# written with Google Highway, which stays private to the build (cmake/sphns_highway.cmake):
# the installed package neither looks for it nor makes its users link libhwy.
find_package(hwy CONFIG REQUIRED)
# Highway targets this build leaves out: HWY_DISABLED_TARGETS, a mask of the target bits of
# hwy/detect_targets.h, for every file of this project (never for an installed package's users).
# Empty (the default): every target. The asan preset sets 6272; CI adds AVX3 (256) where the
# machine has no AVX-512 and that code could not run under the sanitizers (.ci/run).
set(SPHNS_HWY_DISABLED_TARGETS "" CACHE STRING "Highway targets left out (HWY_DISABLED_TARGETS)")
if(SPHNS_HWY_DISABLED_TARGETS)
  add_compile_definitions(HWY_DISABLED_TARGETS=${SPHNS_HWY_DISABLED_TARGETS})
endif()
include(cmake/sphns_highway.cmake)
# The parts of core written with fmt (src/core/<part>.cpp, include/sphns/core/<part>.hpp):
# numbers as text and atomic file replacement, used by the solver and the program only.
set(SPHNS_CORE_FMT_PARTS text atomic_file)
if(NOT SPHNS_SEARCH_ONLY)
  # Run configurations (src/run/run_config.cpp) are TOML files.
  find_package(tomlplusplus REQUIRED)
  # Numbers as text (src/core/text.cpp) and JSON summaries: header-only use, linked as
  # build-only interfaces, so that neither is a dependency of the installed package.
  find_package(fmt REQUIRED)
  find_package(nlohmann_json REQUIRED)
endif()
# The distributed domain (include/sphns/mpi, src/mpi) and the decomposed solver (src/run/mpi;
# docs/mpi.md) are built when MPI is found.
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

# The library is a stack of layers, one folder and one static library each, every one linking
# only the layers below it (cmake/layers.cmake, docs/architecture.md):
#   core -> search -> mpi (with MPI) / cases -> sph -> io -> run -> study
# The install components (docs/architecture.md, "Install components"):
#   search  sphns::core, sphns::search: the neighbour search; OpenMP (static: link only)
#   mpi     sphns::mpi: the distributed search domain; needs search and MPI
#   sph     sphns::cases, sphns::sph, sphns::io, sphns::run and sphns::sphns (all of them): the
#           solver, its cases and files, the run driver; needs search, toml++ (and mpi when
#           built with MPI: the decomposed solver)
# The study (sphns::study) is internal to the program and its tests: not installed.
include(cmake/layers.cmake)
include(cmake/sphns_library.cmake)
sphns_check_layer_folders()

# The version, defined once (project() above), as a generated header.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/sphns/core/version.hpp @ONLY)

if(SPHNS_SEARCH_ONLY)
  # Without fmt, core is its header-only part (an INTERFACE library).
  list(JOIN SPHNS_CORE_FMT_PARTS "|" _sphns_fmt_parts)
  sphns_add_layer(core EXCLUDE "/src/core/(${_sphns_fmt_parts})\\.cpp$")
  target_include_directories(sphns_core INTERFACE
                             $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
else()
  sphns_add_layer(core)
  target_include_directories(sphns_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
  # Numbers as text (src/core/text.cpp): header-only fmt, a build-only interface, so that it is
  # no dependency of the installed package.
  target_link_libraries(sphns_core PRIVATE $<BUILD_INTERFACE:fmt::fmt-header-only>)
endif()

sphns_add_layer(search LINKS core)
# Highway: the private kernels' headers and runtime (cmake/sphns_highway.cmake).
sphns_use_highway(sphns_search RUNTIME)
# The static library's users link the OpenMP runtime: PRIVATE exports $<LINK_ONLY:...>, the
# runtime's libraries without -fopenmp.
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphns_search PRIVATE OpenMP::OpenMP_CXX)
endif()
# The project's own targets that link the search (programs, tests, Python module, ...) compile
# with the build's options, as the layers do; add_subdirectory() users' targets do not.
if(PROJECT_IS_TOP_LEVEL)
  target_link_libraries(sphns_search INTERFACE $<BUILD_INTERFACE:sphns_build_options>)
endif()

if(SPHNS_WITH_MPI)
  sphns_add_layer(mpi LINKS search)
  target_link_libraries(sphns_mpi PUBLIC MPI::MPI_CXX)
  # sphns uses MPI's C interface only. Without these, <mpi.h> pulls in the deprecated C++
  # bindings (Open MPI's mpicxx.h), which do not compile under -Wall -Werror in a user's code
  # that does not treat MPI's headers as system headers.
  target_compile_definitions(sphns_mpi PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

if(NOT SPHNS_SEARCH_ONLY)
  sphns_add_layer(cases LINKS search)
  # Closed meshes' inside test (src/cases/mesh_solid.cpp): CGAL, header-only, with GMP for its
  # exact fallbacks. GCC needs -frounding-math for CGAL's interval arithmetic (CGAL's own
  # setup adds it); only that file gets it, so the other cases compile as before.
  find_path(SPHNS_CGAL_INCLUDE CGAL/Side_of_triangle_mesh.h REQUIRED)
  find_library(SPHNS_GMP_LIBRARY gmp REQUIRED)
  target_include_directories(sphns_cases SYSTEM PRIVATE ${SPHNS_CGAL_INCLUDE})
  target_link_libraries(sphns_cases PRIVATE ${SPHNS_GMP_LIBRARY})
  set_source_files_properties(src/cases/mesh_solid.cpp PROPERTIES COMPILE_OPTIONS
                              "$<$<CXX_COMPILER_ID:GNU>:-frounding-math>")

  sphns_add_layer(sph LINKS cases)
  # The SIMD pair loop (src/sph/pair_loop_simd.cpp) is a Highway foreach_target file, like the
  # search's cell_scan.cpp; its dispatch uses the runtime in sphns_search. It must round as the
  # plain loop does: -ffp-contract=off (every layer has it, sphns_build_options; stated here
  # for that file, whose tests compare bits).
  sphns_use_highway(sphns_sph)
  set_source_files_properties(src/sph/pair_loop_simd.cpp PROPERTIES
                              COMPILE_OPTIONS -ffp-contract=off)

  sphns_add_layer(io LINKS sph)

  # The run: configuration files (toml++, private), the driver, checkpoints and summaries
  # (nlohmann-json, build-only), and with MPI the decomposed solver (src/run/mpi).
  if(SPHNS_WITH_MPI)
    sphns_add_layer(run LINKS io mpi)
  else()
    sphns_add_layer(run LINKS io EXCLUDE "/src/run/mpi/")
  endif()
  target_link_libraries(sphns_run PRIVATE tomlplusplus::tomlplusplus
                        $<BUILD_INTERFACE:fmt::fmt-header-only>
                        $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

  sphns_add_layer(study LINKS run)
  target_link_libraries(sphns_study PRIVATE tomlplusplus::tomlplusplus
                        $<BUILD_INTERFACE:fmt::fmt-header-only>)

  # Everything installed: what a user of the solver links.
  add_library(sphns INTERFACE)
  add_library(sphns::sphns ALIAS sphns)
  target_link_libraries(sphns INTERFACE sphns_run)
  set_target_properties(sphns PROPERTIES EXPORT_NAME sphns)
endif()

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
if(SPHNS_BUILD_APPS OR SPHNS_BUILD_TESTS)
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
  if(SPHNS_SEARCH_ONLY)
    list(TRANSFORM SPHNS_CORE_FMT_PARTS APPEND .hpp OUTPUT_VARIABLE _sphns_fmt_headers)
    sphns_install_component(search sphnsSearchTargets core search
                            EXCLUDE_HEADERS ${_sphns_fmt_headers})
  else()
    sphns_install_component(search sphnsSearchTargets core search)
  endif()
  install(FILES ${PROJECT_BINARY_DIR}/include/sphns/core/version.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphns/core COMPONENT search)
  if(SPHNS_WITH_MPI)
    sphns_install_component(mpi sphnsMpiTargets mpi)
  endif()
  if(NOT SPHNS_SEARCH_ONLY)
    # Without MPI the decomposed solver is not built: its header (which includes <mpi.h>) is
    # not installed either.
    if(SPHNS_WITH_MPI)
      sphns_install_component(sph sphnsSphTargets cases sph io run)
    else()
      sphns_install_component(sph sphnsSphTargets cases sph io run
                              EXCLUDE_HEADERS solver_distribution.hpp)
    endif()
    install(TARGETS sphns EXPORT sphnsTargets COMPONENT sph)
    install(EXPORT sphnsTargets NAMESPACE sphns:: DESTINATION ${SPHNS_INSTALL_CMAKEDIR}
            COMPONENT sph)
  endif()

  set(SPHNS_WITH_OPENMP ${OpenMP_CXX_FOUND})
  set(SPHNS_WITH_MPI_PACKAGE ${SPHNS_WITH_MPI})
  # Highway is looked for only when the search links the system's libhwy (SPHNS_BUNDLE_HWY_RUNTIME
  # OFF, cmake/sphns_highway.cmake); otherwise the installed config does not name it.
  if(SPHNS_BUNDLE_HWY_RUNTIME)
    set(SPHNS_PACKAGE_HWY_CHECK "# Highway's run-time part is in sphns::search: none to find.")
  else()
    set(SPHNS_PACKAGE_HWY_CHECK "_sphns_need(search hwy CONFIG)")
  endif()
  # find_package(sphns) without COMPONENTS: every component this build installs.
  if(SPHNS_SEARCH_ONLY)
    set(SPHNS_DEFAULT_COMPONENTS search)
  else()
    set(SPHNS_DEFAULT_COMPONENTS search sph)
  endif()
  configure_package_config_file(cmake/sphnsConfig.cmake.in
    ${PROJECT_BINARY_DIR}/sphnsConfig.cmake
    INSTALL_DESTINATION ${SPHNS_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphnsConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sphnsConfig.cmake ${PROJECT_BINARY_DIR}/sphnsConfigVersion.cmake
          DESTINATION ${SPHNS_INSTALL_CMAKEDIR} COMPONENT search)
endif()
