# Shared by the consumer projects (included from each project's CMakeLists.txt).

# Fails unless the sphns just found lies under SPHNS_EXPECTED_PREFIX (the prefix the driver
# installed into) and does not export the private warnings target.
function(sphns_consumer_check_package)
  message(STATUS "sphns ${sphns_VERSION} from ${sphns_DIR}")
  if(SPHNS_EXPECTED_PREFIX)
    file(REAL_PATH "${SPHNS_EXPECTED_PREFIX}" expected)
    file(REAL_PATH "${sphns_DIR}" found)
    string(FIND "${found}" "${expected}/" at)
    if(NOT at EQUAL 0)
      message(FATAL_ERROR "found sphns at ${found}, not under the fresh prefix ${expected}")
    endif()
  endif()
  sphns_consumer_expect_no_targets("the sphns package (its private warnings target)"
                                   sphns::sphns_warnings sphns_warnings)
endfunction()

# sphns_consumer_expect_no_targets(<what> <target>...): fails if any of the targets is defined.
function(sphns_consumer_expect_no_targets what)
  foreach(target IN LISTS ARGN)
    if(TARGET ${target})
      message(FATAL_ERROR "${what} defined ${target}")
    endif()
  endforeach()
endfunction()

# sphns_consumer_program(<source> <target to link>): bin/sphns_consumer, the program the driver
# runs, with consumer_checks.hpp. The installed headers are compiled with the project's
# warnings, as non-system headers.
function(sphns_consumer_program source target)
  add_executable(sphns_consumer ${source})
  target_include_directories(sphns_consumer PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_link_libraries(sphns_consumer PRIVATE ${target})
  set_target_properties(sphns_consumer PROPERTIES
    NO_SYSTEM_FROM_IMPORTED ON
    RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_BINARY_DIR}/bin>")
  target_compile_options(sphns_consumer PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion -Werror)
endfunction()
