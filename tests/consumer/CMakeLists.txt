# find_package(sphns) consumer tests: each installs this build into its own scratch prefix, then
# configures, builds and runs a small project against that prefix only (run_consumer.cmake):
#   consumer.find_package  project/: every component (sphns::sphns), a full install
#   consumer.search_only   search_only/: COMPONENTS search and sphns::search alone, toml++ and
#                          nlohmann-json hidden, from a full install (the package must not read
#                          the sph files it has)
#   consumer.search_only_install  the same from an install of the search component alone (its
#                          headers must not need the others)
#   consumer.mpi_only      mpi_only/: COMPONENTS mpi and sphns::mpi (with SPHNS_WITH_MPI), the
#                          solver's dependencies hidden: the distributed search needs none
#   consumer.bad_requests  bad_requests/: missing dependencies, optional and unknown components;
#                          its configuration must fail on the unknown required component
#
# The consumers are configured with this build's compiler, generator, build type and flags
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

# sphns_consumer_test(<name> <project folder> [INSTALL_COMPONENT <c>] [CONFIGURE_ARGS <arg>...]
#                     [EXPECT_CONFIGURE_ERROR <regex>...]): test consumer.<name>.
function(sphns_consumer_test name folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "INSTALL_COMPONENT"
                        "CONFIGURE_ARGS;EXPECT_CONFIGURE_ERROR")
  add_test(NAME consumer.${name}
    COMMAND ${CMAKE_COMMAND}
      "-DSKIP_REASON=${_skip}"
      "-DSPHNS_BINARY_DIR=${PROJECT_BINARY_DIR}"
      "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/${folder}"
      "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${name}"
      "-DINSTALL_COMPONENT=${arg_INSTALL_COMPONENT}"
      "-DCONFIGURE_ARGS=${arg_CONFIGURE_ARGS}"
      "-DEXPECT_CONFIGURE_ERROR=${arg_EXPECT_CONFIGURE_ERROR}"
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
  set_tests_properties(consumer.${name} PROPERTIES
    LABELS "consumer"
    TIMEOUT 600
    SKIP_REGULAR_EXPRESSION "SPHNS_CONSUMER_SKIPPED")
endfunction()

sphns_consumer_test(find_package project)
# "A machine without toml++, nlohmann-json and fmt": the search component alone must not look for
# them.
set(_hide_sph_dependencies -DCMAKE_DISABLE_FIND_PACKAGE_tomlplusplus=ON
                           -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
                           -DCMAKE_DISABLE_FIND_PACKAGE_fmt=ON)
sphns_consumer_test(search_only search_only CONFIGURE_ARGS ${_hide_sph_dependencies})
sphns_consumer_test(search_only_install search_only
  INSTALL_COMPONENT search
  CONFIGURE_ARGS ${_hide_sph_dependencies} -DSPHNS_EXPECT_SEARCH_ONLY_PREFIX=ON)
if(SPHNS_WITH_MPI)
  sphns_consumer_test(mpi_only mpi_only CONFIGURE_ARGS ${_hide_sph_dependencies})
endif()
sphns_consumer_test(bad_requests bad_requests
  EXPECT_CONFIGURE_ERROR "bad_requests: the non-required requests behaved"
                         "sphns has no component 'no_such_component'")
