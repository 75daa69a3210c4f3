# An MPI user: find_package(sphns COMPONENTS mpi) gives sphns::mpi and the search and sph
# components it builds on (the decomposed solver).
cmake_minimum_required(VERSION 3.25)
project(sphns_mpi_consumer LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/../consumer_common.cmake)

find_package(sphns CONFIG REQUIRED COMPONENTS mpi)
sphns_consumer_check_package()
if(NOT sphns_mpi_FOUND OR NOT TARGET sphns::search OR NOT TARGET sphns::sph
   OR NOT TARGET MPI::MPI_CXX)
  message(FATAL_ERROR "find_package(sphns COMPONENTS mpi) did not give sphns::mpi, "
                      "sphns::search, sphns::sph and MPI::MPI_CXX")
endif()
sphns_consumer_program(main.cpp sphns::mpi)
