# A project that uses an installed sphns the way a user would: every component.
cmake_minimum_required(VERSION 3.25)
project(sphns_consumer LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/../consumer_common.cmake)

find_package(sphns REQUIRED)
sphns_consumer_check_package()
foreach(target IN ITEMS sphns::core sphns::search sphns::cases sphns::sph sphns::io sphns::run
                       sphns::sphns)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "find_package(sphns) without components did not define ${target}")
  endif()
endforeach()

# The study is internal to the program: never installed.
sphns_consumer_expect_no_targets("find_package(sphns)" sphns::study)
if(EXISTS "${SPHNS_EXPECTED_PREFIX}/include/sphns/study")
  message(FATAL_ERROR "the prefix holds the study's headers, which are internal to the program")
endif()
sphns_consumer_program(main.cpp sphns::sphns)
