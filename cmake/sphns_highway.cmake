# Google Highway, private to the build (included by CMakeLists.txt after find_package(hwy)).
#
# The SIMD kernels (src/search/cell_scan.cpp, src/sph/pair_loop_simd.cpp) are Highway
# foreach_target files: compiled for every x86-64 target and dispatched at run time. The dispatch
# needs Highway's small run-time part: hwy/targets.cc (CPU detection, the chosen target) and
# hwy/per_target.cc. Debian ships it only in the shared libhwy (dpkg -L libhwy-dev: no
# libhwy.a), and a static sphns_search that links hwy::hwy exports $<LINK_ONLY:hwy::hwy>, so
# that the package had to find Highway and every user linked libhwy.so.
#
# What is done instead (SPHNS_BUNDLE_HWY_RUNTIME, the default when the Highway found is the
# version of the copy):
# - those two files, as released in Highway 1.0.3 (third_party/highway, Apache-2.0), are
#   compiled into sphns_search itself (an object library, no warnings of ours);
# - every Highway file of the project, those two included, is compiled with the namespace hwy
#   renamed (-Dhwy=sphns_hwy) and HWY_STATIC_DEFINE (no shared-library export attributes). The
#   copy's symbols are then sphns_hwy::..., which cannot clash with a libhwy (of any version)
#   that a user's program links too, and the target it chooses is its own;
# - Highway is linked only as $<BUILD_INTERFACE:sphns_highway> (its headers): the exported
#   targets do not name it and the installed package does not look for it.
# Highway's headers are those of the hwy package found at build time, so the copy must be of the
# same version (the run-time part's declarations and target bits change between releases). With
# another Highway, SPHNS_BUNDLE_HWY_RUNTIME is OFF: the libraries link the system's libhwy as
# before (the export names hwy::hwy, the package looks for hwy).
#
# Alternatives left: $<BUILD_INTERFACE:hwy::hwy> alone leaves the installed libraries with
# undefined hwy:: symbols; a static libhwy is not shipped; bundling libhwy.so with the install
# still makes every user link it.

set(SPHNS_BUNDLED_HWY_VERSION 1.0.3)
if(hwy_VERSION VERSION_EQUAL SPHNS_BUNDLED_HWY_VERSION)
  set(_sphns_bundle_hwy ON)
else()
  set(_sphns_bundle_hwy OFF)
endif()
option(SPHNS_BUNDLE_HWY_RUNTIME
       "Compile Highway's run-time dispatch (third_party/highway) into sphns_search"
       ${_sphns_bundle_hwy})
if(SPHNS_BUNDLE_HWY_RUNTIME AND NOT hwy_VERSION VERSION_EQUAL SPHNS_BUNDLED_HWY_VERSION)
  message(FATAL_ERROR "SPHNS_BUNDLE_HWY_RUNTIME needs Highway ${SPHNS_BUNDLED_HWY_VERSION} (the "
                      "version of third_party/highway), but Highway ${hwy_VERSION} was found: "
                      "configure with -DSPHNS_BUNDLE_HWY_RUNTIME=OFF to link the system's libhwy")
endif()
if(NOT SPHNS_BUNDLE_HWY_RUNTIME)
  message(STATUS "sphns: SPHNS_BUNDLE_HWY_RUNTIME is OFF (Highway ${hwy_VERSION} found, the "
                 "bundled run-time part is ${SPHNS_BUNDLED_HWY_VERSION}'s): the search links the "
                 "system's libhwy and the installed package looks for hwy")
endif()

# What a Highway file of this project compiles with; linked only as a BUILD_INTERFACE.
add_library(sphns_highway INTERFACE)
# AVX3_DL (AVX-512 with VBMI2/VNNI: Ice Lake, Zen 4 and later) as a dynamic target too. Without
# it, Highway 1.0.3 refuses a -march=native build on such CPUs ("best baseline should be
# included in dynamic targets"), because its static target would be AVX3_DL.
target_compile_definitions(sphns_highway INTERFACE HWY_WANT_AVX3_DL)
if(SPHNS_BUNDLE_HWY_RUNTIME)
  # hwy::hwy's include directories, without its HWY_SHARED_DEFINE and without libhwy.
  target_include_directories(sphns_highway INTERFACE
                             $<TARGET_PROPERTY:hwy::hwy,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(sphns_highway INTERFACE HWY_STATIC_DEFINE hwy=sphns_hwy)
  set(_sphns_hwy_dir ${PROJECT_SOURCE_DIR}/third_party/highway)
  add_library(sphns_hwy_runtime OBJECT ${_sphns_hwy_dir}/hwy/targets.cc
                                       ${_sphns_hwy_dir}/hwy/per_target.cc)
  # per_target.cc includes itself as "hwy/per_target.cc" (foreach_target); the folder holds no
  # headers, so Highway's own are found after it.
  target_include_directories(sphns_hwy_runtime PRIVATE ${_sphns_hwy_dir})
  target_link_libraries(sphns_hwy_runtime PRIVATE sphns_highway)
  set_target_properties(sphns_hwy_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)
else()
  target_link_libraries(sphns_highway INTERFACE hwy::hwy)
endif()

# sphns_use_highway(<target> [RUNTIME]): <target>'s sources may include Highway. RUNTIME: the
# target holds Highway's run-time part (sphns_search; the others link it).
function(sphns_use_highway target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "RUNTIME" "" "")
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:sphns_highway>)
  if(NOT SPHNS_BUNDLE_HWY_RUNTIME)
    # A static library's users then link libhwy: exported as $<LINK_ONLY:hwy::hwy>.
    target_link_libraries(${target} PRIVATE hwy::hwy)
  elseif(arg_RUNTIME)
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:sphns_hwy_runtime>)
  endif()
endfunction()
