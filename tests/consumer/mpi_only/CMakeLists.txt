# An MPI user of the distributed search: find_package(sphns COMPONENTS mpi) gives sphns::mpi and
# the search it builds on, and nothing of the solver, on "a machine without toml++" (the driver
# hides the solver's dependencies, as for search_only).
cmake_minimum_required(VERSION 3.25)
project(sphns_mpi_consumer LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/../consumer_common.cmake)

foreach(package IN ITEMS tomlplusplus nlohmann_json fmt)
  if(NOT CMAKE_DISABLE_FIND_PACKAGE_${package})
    message(FATAL_ERROR "configure with -DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON")
  endif()
endforeach()

find_package(sphns CONFIG REQUIRED COMPONENTS mpi)
sphns_consumer_check_package()
if(NOT sphns_mpi_FOUND OR NOT TARGET sphns::search OR NOT TARGET MPI::MPI_CXX)
  message(FATAL_ERROR "find_package(sphns COMPONENTS mpi) did not give sphns::mpi, "
                      "sphns::search and MPI::MPI_CXX")
endif()
# The distributed search does not bring the solver.
sphns_consumer_expect_no_targets("find_package(sphns COMPONENTS mpi)"
                                 sphns::sph sphns::run sphns::sphns tomlplusplus::tomlplusplus)
sphns_consumer_program(main.cpp sphns::mpi)
