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
# Run configurations (src/sph/run_config.cpp) are TOML files.
find_package(tomlplusplus REQUIRED)

# Every .cpp under src/ belongs to the library (src/search, src/cases, src/io, src/sph, ...).
file(GLOB_RECURSE SPHNS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(sphns ${SPHNS_SOURCES})
add_library(sphns::sphns ALIAS sphns)
target_include_directories(sphns PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(sphns PUBLIC cxx_std_20)
# The neighbour contract compares squared distances computed exactly as squared_distance()
# writes them; fused multiply-adds would let vectorized and scalar code round differently.
target_compile_options(sphns PUBLIC -ffp-contract=off)
target_link_libraries(sphns PRIVATE $<BUILD_INTERFACE:sphns_warnings> tomlplusplus::tomlplusplus)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphns PUBLIC OpenMP::OpenMP_CXX)
endif()
set_target_properties(sphns PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME sphns)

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

if(SPHNS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SPHNS_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS sphns EXPORT sphnsTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/sphns DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT sphnsTargets NAMESPACE sphns:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphns)
  configure_package_config_file(cmake/sphnsConfig.cmake.in
    ${PROJECT_BINARY_DIR}/sphnsConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphns)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphnsConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sphnsConfig.cmake ${PROJECT_BINARY_DIR}/sphnsConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphns)
endif()
