# A project that uses an installed sphns the way a user would.
cmake_minimum_required(VERSION 3.25)
project(sphns_consumer LANGUAGES CXX)

find_package(sphns REQUIRED)
message(STATUS "sphns ${sphns_VERSION} from ${sphns_DIR}")

# The driver passes the prefix it installed into: make sure that is the sphns we found.
if(SPHNS_EXPECTED_PREFIX)
  file(REAL_PATH "${SPHNS_EXPECTED_PREFIX}" expected)
  file(REAL_PATH "${sphns_DIR}" found)
  string(FIND "${found}" "${expected}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "found sphns at ${found}, not under the fresh prefix ${expected}")
  endif()
endif()
# The warnings target is private to the sphns build and must not be exported.
if(TARGET sphns::sphns_warnings OR TARGET sphns_warnings)
  message(FATAL_ERROR "the sphns package exports its private warnings target")
endif()

add_executable(sphns_consumer main.cpp)
target_link_libraries(sphns_consumer PRIVATE sphns::sphns)
# The installed headers are compiled with the project's warnings, as non-system headers.
set_target_properties(sphns_consumer PROPERTIES
  NO_SYSTEM_FROM_IMPORTED ON
  RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_BINARY_DIR}/bin>")
target_compile_options(sphns_consumer PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                              -Wno-sign-conversion -Werror)
