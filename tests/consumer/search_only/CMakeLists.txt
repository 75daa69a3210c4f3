# A search-only user: find_package(sphns COMPONENTS search) and sphns::search alone, on "a
# machine without toml++, nlohmann-json and fmt" (the driver hides them with
# CMAKE_DISABLE_FIND_PACKAGE_<name>). With SPHNS_EXPECT_SEARCH_ONLY_PREFIX the prefix must hold
# the search component alone (cmake --install --component search).
cmake_minimum_required(VERSION 3.25)
project(sphns_search_consumer LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/../consumer_common.cmake)

# The test means nothing unless the driver hid the sph component's dependencies.
foreach(package IN ITEMS tomlplusplus nlohmann_json fmt)
  if(NOT CMAKE_DISABLE_FIND_PACKAGE_${package})
    message(FATAL_ERROR "configure with -DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON")
  endif()
endforeach()
if(SPHNS_EXPECT_SEARCH_ONLY_PREFIX AND EXISTS "${SPHNS_EXPECTED_PREFIX}/include/sphns/sph")
  message(FATAL_ERROR "the prefix holds the sph headers: install only the search component")
endif()

find_package(sphns CONFIG REQUIRED COMPONENTS search)
sphns_consumer_check_package()
if(NOT sphns_search_FOUND)
  message(FATAL_ERROR "sphns_search_FOUND is not set")
endif()
# Nothing of the sph component was read.
sphns_consumer_expect_no_targets("find_package(sphns COMPONENTS search)"
                                 sphns::sph sphns::sphns tomlplusplus::tomlplusplus)
# Highway is a link dependency of the search library (exported as $<LINK_ONLY:hwy::hwy> when it
# is static), so the package must have found it.
if(NOT TARGET hwy::hwy)
  message(FATAL_ERROR "find_package(sphns COMPONENTS search) did not find Highway (hwy::hwy)")
endif()
get_target_property(type sphns::search TYPE)
get_target_property(links sphns::search INTERFACE_LINK_LIBRARIES)
if(type STREQUAL "STATIC_LIBRARY" AND NOT links MATCHES "hwy::hwy")
  message(FATAL_ERROR "the static sphns::search does not link hwy::hwy: ${links}")
endif()

sphns_consumer_program(main.cpp sphns::search)
