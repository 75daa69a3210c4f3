# find_package(sphns) consumer tests: each installs this build into its own scratch prefix, then
# configures, builds and runs a small project against that prefix only (run_consumer.cmake):
#   consumer.find_package  project/: every component (sphns::sphns), a full install
#   consumer.search_only   search_only/: COMPONENTS search and sphns::search alone, toml++ and
#                          nlohmann-json hidden, from a full install (the package must not read
#                          the sph files it has)
#   consumer.search_only_install  the same from an install of the search component alone (its
#                          headers must not need the others)
#   consumer.search_only_build  the same from a build of the sources configured with
#                          SPHNS_SEARCH_ONLY, the solver's, the program's and the tests'
#                          dependencies made unfindable (CMAKE_DISABLE_FIND_PACKAGE_<name>: a
#                          REQUIRED look-up of one of them fails the configuration)
#   consumer.mpi_only      mpi_only/: COMPONENTS mpi and sphns::mpi (with SPHNS_WITH_MPI), the
#                          solver's dependencies hidden: the distributed search needs none
#   consumer.bad_requests  bad_requests/: missing dependencies, optional and unknown components;
#                          its configuration must fail on the unknown required component
#   consumer.headers       headers/: every installed header of core and search (globbed from the
#                          install) in one translation unit, compiled with -Wall -Wextra
#                          -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Werror, as
#                          non-system headers
#   consumer.headers_clang the same with clang++ (when found: clang++-16 on Debian 12)
#
# Every consumer also checks that the package leaves its build's flags to itself: no compile
# command of the consumer has -ffp-contract or -fopenmp (the driver reads its
# compile_commands.json). With the bundled Highway run-time part (SPHNS_BUNDLE_HWY_RUNTIME,
# cmake/sphns_highway.cmake) Highway is hidden from every consumer too
# (CMAKE_DISABLE_FIND_PACKAGE_hwy), the exported targets must not name it (consumer_common.cmake)
# and the program must not need libhwy (readelf -d).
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

set(_private_hwy_args "")
set(_forbidden_needed "")
if(SPHNS_BUNDLE_HWY_RUNTIME)
  set(_private_hwy_args -DSPHNS_EXPECT_PRIVATE_HWY=ON -DCMAKE_DISABLE_FIND_PACKAGE_hwy=ON)
  set(_forbidden_needed "libhwy")
endif()

# sphns_consumer_test(<name> <project folder> [NO_RUN] [INSTALL_COMPONENT <c>]
#                     [CXX_COMPILER <compiler>] [TIMEOUT <s>] [CONFIGURE_ARGS <arg>...]
#                     [SPHNS_BUILD_ARGS <arg>...] [EXPECT_CONFIGURE_ERROR <regex>...]): test
# consumer.<name> (run_consumer.cmake says what each argument does; CXX_COMPILER: the
# consumer's compiler, this build's by default).
function(sphns_consumer_test name folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "NO_RUN" "INSTALL_COMPONENT;CXX_COMPILER;TIMEOUT"
                        "CONFIGURE_ARGS;SPHNS_BUILD_ARGS;EXPECT_CONFIGURE_ERROR")
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 600)
  endif()
  set(configure ${arg_CONFIGURE_ARGS} ${_private_hwy_args})
  add_test(NAME consumer.${name}
    COMMAND ${CMAKE_COMMAND}
      "-DSKIP_REASON=${_skip}"
      "-DSPHNS_BINARY_DIR=${PROJECT_BINARY_DIR}"
      "-DSPHNS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "-DSPHNS_BUILD_ARGS=${arg_SPHNS_BUILD_ARGS}"
      "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/${folder}"
      "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${name}"
      "-DINSTALL_COMPONENT=${arg_INSTALL_COMPONENT}"
      "-DCONFIGURE_ARGS=${configure}"
      "-DEXPECT_CONFIGURE_ERROR=${arg_EXPECT_CONFIGURE_ERROR}"
      "-DFORBIDDEN_COMPILE_FLAGS=-ffp-contract;-fopenmp"
      "-DFORBIDDEN_NEEDED=${_forbidden_needed}"
      "-DNO_RUN=${arg_NO_RUN}"
      "-DGENERATOR=${CMAKE_GENERATOR}"
      "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
      "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DCONSUMER_CXX_COMPILER=${arg_CXX_COMPILER}"
      "-DCONFIG=$<CONFIG>"
      "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
      "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
      "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${_config_upper}}"
      "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
      "-DSHARED_LINKER_FLAGS=${CMAKE_SHARED_LINKER_FLAGS}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(consumer.${name} PROPERTIES
    LABELS "consumer"
    TIMEOUT ${arg_TIMEOUT}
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
# The sources configured for the search alone on "a machine without the solver's, the program's,
# the tests' and the benchmarks' dependencies" (and this build's Highway targets, for its
# compile time), built (core, search and, with MPI, mpi: about 2 minutes on 2 cores) and
# installed whole.
set(_search_only_build_args -DSPHNS_SEARCH_ONLY=ON
    "-DSPHNS_HWY_DISABLED_TARGETS=${SPHNS_HWY_DISABLED_TARGETS}")
foreach(package IN ITEMS tomlplusplus fmt nlohmann_json CLI11 GTest benchmark nanoflann
                         pybind11)
  list(APPEND _search_only_build_args -DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON)
endforeach()
sphns_consumer_test(search_only_build search_only
  TIMEOUT 1200
  SPHNS_BUILD_ARGS ${_search_only_build_args}
  CONFIGURE_ARGS ${_hide_sph_dependencies} -DSPHNS_EXPECT_SEARCH_ONLY_PREFIX=ON
                 -DSPHNS_EXPECT_SEARCH_ONLY_BUILD=ON)
if(SPHNS_WITH_MPI)
  sphns_consumer_test(mpi_only mpi_only CONFIGURE_ARGS ${_hide_sph_dependencies})
endif()
sphns_consumer_test(bad_requests bad_requests
  EXPECT_CONFIGURE_ERROR "bad_requests: the non-required requests behaved"
                         "sphns has no component 'no_such_component'")
# Strict warnings over every installed header of the search component.
sphns_consumer_test(headers headers NO_RUN INSTALL_COMPONENT search)
find_program(SPHNS_CLANG_CXX NAMES clang++-16 clang++)
if(SPHNS_CLANG_CXX AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  sphns_consumer_test(headers_clang headers NO_RUN INSTALL_COMPONENT search
                      CXX_COMPILER ${SPHNS_CLANG_CXX})
endif()
