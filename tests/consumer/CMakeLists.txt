# find_package(sphns) consumer test: installs this build into a scratch prefix, then configures,
# builds and runs the small project in project/ against that prefix only (run_consumer.cmake).
#
# The consumer is configured with this build's compiler, generator, build type and flags
# (CMAKE_CXX_FLAGS, the per-configuration flags, CMAKE_EXE_LINKER_FLAGS), so that a sanitizer
# build (the asan preset) links its sanitized static library into a consumer built the same way.
if(NOT SPHNS_INSTALL)
  set(_skip "SPHNS_INSTALL is OFF: there is no install to consume")
elseif(CMAKE_CROSSCOMPILING)
  set(_skip "cross-compiling: the consumer could not run here")
else()
  set(_skip "")
endif()

string(TOUPPER "${CMAKE_BUILD_TYPE}" _config_upper)
add_test(NAME consumer.find_package
  COMMAND ${CMAKE_COMMAND}
    "-DSKIP_REASON=${_skip}"
    "-DSPHNS_BINARY_DIR=${PROJECT_BINARY_DIR}"
    "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project"
    "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package"
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCONFIG=$<CONFIG>"
    "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${_config_upper}}"
    "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    "-DSHARED_LINKER_FLAGS=${CMAKE_SHARED_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer.find_package PROPERTIES
  LABELS "consumer"
  TIMEOUT 600
  SKIP_REGULAR_EXPRESSION "SPHNS_CONSUMER_SKIPPED")
