# Shared by the consumer projects (included from each project's CMakeLists.txt).

# Fails unless the sphns just found lies under SPHNS_EXPECTED_PREFIX (the prefix the driver
# installed into), does not export the private warnings target and leaves its build's flags to
# itself (sphns_consumer_check_exports).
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
  sphns_consumer_check_exports()
endfunction()

# The imported sphns:: targets add no compile option (-ffp-contract=off and -fopenmp are the
# library's own); the OpenMP runtime, when sphns uses it, is linked only ($<LINK_ONLY:...>).
# With SPHNS_EXPECT_PRIVATE_HWY (the bundled Highway run-time part), nothing the package
# installed and read names hwy, and no hwy target was defined.
function(sphns_consumer_check_exports)
  get_property(imported DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTY IMPORTED_TARGETS)
  list(FILTER imported INCLUDE REGEX "^sphns::")
  if(NOT imported)
    message(FATAL_ERROR "no imported sphns:: target in ${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  foreach(target IN LISTS imported)
    get_target_property(options ${target} INTERFACE_COMPILE_OPTIONS)
    if(options)
      message(FATAL_ERROR "${target} adds compile options to its users: ${options}")
    endif()
    get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
    if(SPHNS_EXPECT_PRIVATE_HWY AND links MATCHES "hwy")
      message(FATAL_ERROR "${target} links Highway: ${links}")
    endif()
    # Outside $<LINK_ONLY:...>, OpenMP::OpenMP_CXX would bring -fopenmp.
    string(REPLACE "$<LINK_ONLY:OpenMP::OpenMP_CXX>" "" rest "${links}")
    if(rest MATCHES "OpenMP::")
      message(FATAL_ERROR "${target} passes OpenMP's compile flags on: ${links}")
    endif()
  endforeach()
  if(TARGET OpenMP::OpenMP_CXX AND TARGET sphns::search)
    get_target_property(links sphns::search INTERFACE_LINK_LIBRARIES)
    if(NOT links MATCHES "LINK_ONLY:OpenMP::OpenMP_CXX")
      message(FATAL_ERROR "sphns::search does not link the OpenMP runtime: ${links}")
    endif()
  endif()
  if(NOT SPHNS_EXPECT_PRIVATE_HWY)
    return()
  endif()
  sphns_consumer_expect_no_targets("the sphns package (Highway is private to it)" hwy::hwy)
  # The export files, and the config's code (its comments may explain why Highway is absent).
  file(GLOB exports "${sphns_DIR}/sphns*Targets*.cmake")
  foreach(file IN LISTS exports ITEMS "${sphns_DIR}/sphnsConfig.cmake")
    file(STRINGS "${file}" mentions REGEX "^[ \t]*[^# \t].*hwy")
    if(mentions)
      message(FATAL_ERROR "${file} names Highway: ${mentions}")
    endif()
  endforeach()
  list(LENGTH exports count)
  message(STATUS "sphns: ${count} export file(s) and the config without Highway, no compile "
                 "options exported")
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
