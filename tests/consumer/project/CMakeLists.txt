# A project that uses an installed sphns the way a user would: every component.
cmake_minimum_required(VERSION 3.25)
project(sphns_consumer LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/../consumer_common.cmake)

find_package(sphns REQUIRED)
sphns_consumer_check_package()
foreach(target IN ITEMS sphns::search sphns::sph sphns::sphns)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "find_package(sphns) without components did not define ${target}")
  endif()
endforeach()

sphns_consumer_program(main.cpp sphns::sphns)
