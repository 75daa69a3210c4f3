# Requests that the sphns package must refuse, against a full install. The non-required ones
# must leave sphns not found (or the optional component alone missing) with a reason; the last,
# REQUIRED with an unknown component, must stop the configuration (the driver expects it to).
cmake_minimum_required(VERSION 3.25)
project(sphns_bad_requests LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/../consumer_common.cmake)

function(expect_not_found why_pattern)
  if(sphns_FOUND)
    message(FATAL_ERROR "find_package(sphns ${ARGN}) succeeded, but it must fail")
  endif()
  if(NOT sphns_NOT_FOUND_MESSAGE MATCHES "${why_pattern}")
    message(FATAL_ERROR "find_package(sphns ${ARGN}): the reason '${sphns_NOT_FOUND_MESSAGE}' "
                        "does not match '${why_pattern}'")
  endif()
  sphns_consumer_expect_no_targets("the failed find_package(sphns ${ARGN})"
                                   sphns::search sphns::sph sphns::sphns)
endfunction()

# A component whose dependency is missing: the reason names the dependency.
set(CMAKE_DISABLE_FIND_PACKAGE_tomlplusplus ON)
find_package(sphns CONFIG QUIET COMPONENTS sph)
expect_not_found("component 'sph' not found: it needs the package tomlplusplus" COMPONENTS sph)
unset(CMAKE_DISABLE_FIND_PACKAGE_tomlplusplus)

# An unknown component, not required: sphns is not found, and says why.
find_package(sphns CONFIG QUIET COMPONENTS search no_such_component)
expect_not_found("sphns has no component 'no_such_component'" COMPONENTS no_such_component)

# An unknown optional component: sphns is found without it.
find_package(sphns CONFIG QUIET COMPONENTS search OPTIONAL_COMPONENTS no_such_component)
if(NOT sphns_FOUND OR sphns_no_such_component_FOUND OR NOT TARGET sphns::search)
  message(FATAL_ERROR "an unknown optional component must leave sphns found without it")
endif()
sphns_consumer_check_package()

message(STATUS "bad_requests: the non-required requests behaved")
find_package(sphns CONFIG REQUIRED COMPONENTS search no_such_component)
message(FATAL_ERROR "find_package(sphns REQUIRED COMPONENTS no_such_component) did not stop")
