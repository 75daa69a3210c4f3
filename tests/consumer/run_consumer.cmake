# Driver of the consumer tests (cmake -P). Steps: install the sphns build tree (or only its
# INSTALL_COMPONENT) into WORK_DIR/prefix, configure CONSUMER_SOURCE_DIR with CMAKE_PREFIX_PATH
# set to that prefix alone (plus CONFIGURE_ARGS), build it, run its bin/sphns_consumer. Any
# failing step fails the test with that step's output.
#
# With EXPECT_CONFIGURE_ERROR (regular expressions), the configuration must instead fail with an
# output that matches every one of them (white space taken as single spaces); nothing is built.
cmake_minimum_required(VERSION 3.25)

if(SKIP_REASON)
  # The test's SKIP_REGULAR_EXPRESSION matches this line.
  message("SPHNS_CONSUMER_SKIPPED: ${SKIP_REASON}")
  return()
endif()

foreach(var SPHNS_BINARY_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: ${var} is not set")
  endif()
endforeach()

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${name} failed (${rc}):\n${ARGN}\n${out}")
  endif()
  message(STATUS "consumer test: ${name}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(config_args "")
if(CONFIG)
  set(config_args --config "${CONFIG}")
endif()

set(component_args "")
if(INSTALL_COMPONENT)
  set(component_args --component "${INSTALL_COMPONENT}")
endif()
step(install ${CMAKE_COMMAND} --install "${SPHNS_BINARY_DIR}" --prefix "${prefix}" ${config_args}
     ${component_args})

set(configure_args
  -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  "-DSPHNS_EXPECTED_PREFIX=${prefix}"
  # Only the fresh prefix may provide sphns: no package registries.
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
  "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}"
  "-DCMAKE_SHARED_LINKER_FLAGS=${SHARED_LINKER_FLAGS}"
  ${CONFIGURE_ARGS})
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(BUILD_TYPE)
  string(TOUPPER "${BUILD_TYPE}" upper)
  list(APPEND configure_args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
       "-DCMAKE_CXX_FLAGS_${upper}=${CXX_FLAGS_CONFIG}")
endif()

if(EXPECT_CONFIGURE_ERROR)
  execute_process(COMMAND ${CMAKE_COMMAND} ${configure_args}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(rc EQUAL 0)
    message(FATAL_ERROR "consumer test: the configuration succeeded, but it must fail:\n${out}")
  endif()
  # CMake wraps the lines of error messages: match against the output with its white space
  # runs made single spaces.
  string(REGEX REPLACE "[ \t\r\n]+" " " flat "${out}")
  foreach(pattern IN LISTS EXPECT_CONFIGURE_ERROR)
    if(NOT flat MATCHES "${pattern}")
      message(FATAL_ERROR "consumer test: the failed configuration's output does not match "
                          "'${pattern}':\n${out}")
    endif()
  endforeach()
  message(STATUS "consumer test: configure failed as expected")
  return()
endif()
step(configure ${CMAKE_COMMAND} ${configure_args})
step(build ${CMAKE_COMMAND} --build "${build}" ${config_args})
step(run "${build}/bin/sphns_consumer")
message("${step_output}")
