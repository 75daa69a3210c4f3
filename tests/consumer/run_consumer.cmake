# Driver of the consumer tests (cmake -P). Steps: install the sphns build tree (or only its
# INSTALL_COMPONENT) into WORK_DIR/prefix, configure CONSUMER_SOURCE_DIR with CMAKE_PREFIX_PATH
# set to that prefix alone (plus CONFIGURE_ARGS), build it, check its compile commands and
# program, run its bin/sphns_consumer. Any failing step fails the test with that step's output.
#
# With SPHNS_BUILD_ARGS, the sphns sources (SPHNS_SOURCE_DIR) are first configured with them
# (and this build's generator, compiler, build type and flags) and built in WORK_DIR/sphns,
# and that build is installed instead of SPHNS_BINARY_DIR.
#
# After the build:
# - no compile command of the consumer may match FORBIDDEN_COMPILE_FLAGS (regular expressions;
#   those in this build's own CXX_FLAGS, which the consumer is given too, excepted): the
#   package's flags that must not reach its users' sources;
# - bin/sphns_consumer may need (readelf -d, NEEDED) no shared library matching
#   FORBIDDEN_NEEDED;
# - NO_RUN: the project builds no program (compiling is the test).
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

set(flag_args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}"
              "-DCMAKE_SHARED_LINKER_FLAGS=${SHARED_LINKER_FLAGS}")
set(build_type_args "")
if(BUILD_TYPE)
  string(TOUPPER "${BUILD_TYPE}" upper)
  list(APPEND build_type_args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
       "-DCMAKE_CXX_FLAGS_${upper}=${CXX_FLAGS_CONFIG}")
endif()
set(make_args "")
if(MAKE_PROGRAM)
  list(APPEND make_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()

set(installed "${SPHNS_BINARY_DIR}")
if(SPHNS_BUILD_ARGS)
  set(installed "${WORK_DIR}/sphns")
  step(sphns_configure ${CMAKE_COMMAND} -S "${SPHNS_SOURCE_DIR}" -B "${installed}"
       -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" ${flag_args} ${build_type_args}
       ${make_args} ${SPHNS_BUILD_ARGS})
  message("${step_output}")
  # A package made unfindable for that build must not even have been looked for: CMake then
  # lists its CMAKE_DISABLE_FIND_PACKAGE_<name> among the variables the project did not use.
  string(REGEX REPLACE "[ \t\r\n]+" " " flat "${step_output}")
  string(FIND "${flat}" "were not used by the project:" at)
  set(unused "")
  if(at GREATER_EQUAL 0)
    string(SUBSTRING "${flat}" ${at} -1 unused)
  endif()
  foreach(arg IN LISTS SPHNS_BUILD_ARGS)
    if(NOT arg MATCHES "^-D(CMAKE_DISABLE_FIND_PACKAGE_[A-Za-z0-9_]+)=")
      continue()
    endif()
    set(variable "${CMAKE_MATCH_1}")
    if(NOT unused MATCHES " ${variable} ")
      message(FATAL_ERROR "consumer test: the sphns build looked for a package it was told "
                          "is missing (${variable} was used):\n${step_output}")
    endif()
  endforeach()
  step(sphns_build ${CMAKE_COMMAND} --build "${installed}" ${config_args} --parallel 2)
endif()

set(component_args "")
if(INSTALL_COMPONENT)
  set(component_args --component "${INSTALL_COMPONENT}")
endif()
step(install ${CMAKE_COMMAND} --install "${installed}" --prefix "${prefix}" ${config_args}
     ${component_args})

if(NOT CONSUMER_CXX_COMPILER)
  set(CONSUMER_CXX_COMPILER "${CXX_COMPILER}")
endif()
set(configure_args
  -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  "-DSPHNS_EXPECTED_PREFIX=${prefix}"
  # Only the fresh prefix may provide sphns: no package registries.
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
  # For the check of the compile commands below.
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
  ${flag_args} ${make_args} ${build_type_args}
  ${CONFIGURE_ARGS})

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

# The package's flags that must not reach the consumer's sources.
file(READ "${build}/compile_commands.json" commands)
string(REGEX MATCHALL "\"command\": \"[^\n]*" lines "${commands}")
list(LENGTH lines count)
if(count EQUAL 0)
  message(FATAL_ERROR "consumer test: no compile command in ${build}/compile_commands.json")
endif()
foreach(flag IN LISTS FORBIDDEN_COMPILE_FLAGS)
  if("${CXX_FLAGS} ${CXX_FLAGS_CONFIG}" MATCHES "${flag}")
    continue()  # the consumer was given it with this build's own flags
  endif()
  foreach(line IN LISTS lines)
    if(line MATCHES "${flag}")
      message(FATAL_ERROR "consumer test: the package added '${CMAKE_MATCH_0}' to the "
                          "consumer's compile command:\n${line}")
    endif()
  endforeach()
endforeach()
message(STATUS "consumer test: ${count} compile command(s) without "
               "'${FORBIDDEN_COMPILE_FLAGS}': ok")

if(NO_RUN)
  return()
endif()
if(FORBIDDEN_NEEDED)
  find_program(READELF readelf)
  if(NOT READELF)
    message(FATAL_ERROR "consumer test: readelf (binutils) is needed to check the program's "
                        "shared libraries")
  endif()
  step(needed ${READELF} -d "${build}/bin/sphns_consumer")
  string(REGEX MATCHALL "\\(NEEDED\\)[^\n]*" needed "${step_output}")
  foreach(line IN LISTS needed)
    if(line MATCHES "${FORBIDDEN_NEEDED}")
      message(FATAL_ERROR "consumer test: the program needs ${line}:\n${step_output}")
    endif()
  endforeach()
  message(STATUS "consumer test: no shared library matching '${FORBIDDEN_NEEDED}': ok")
endif()
step(run "${build}/bin/sphns_consumer")
message("${step_output}")
