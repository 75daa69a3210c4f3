# A search-only user: find_package(sphns COMPONENTS search) and sphns::search alone, on "a
# machine without toml++, nlohmann-json and fmt" (the driver hides them with
# CMAKE_DISABLE_FIND_PACKAGE_<name>), and without Highway when sphns bundles its run-time part
# (SPHNS_EXPECT_PRIVATE_HWY). With SPHNS_EXPECT_SEARCH_ONLY_PREFIX the prefix must hold the
# search component alone (cmake --install --component search, or a SPHNS_SEARCH_ONLY build);
# with SPHNS_EXPECT_SEARCH_ONLY_BUILD it comes from a SPHNS_SEARCH_ONLY build, whose default
# components are the search alone and whose core has no fmt-based parts.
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
if(SPHNS_EXPECT_SEARCH_ONLY_BUILD)
  foreach(header IN ITEMS text.hpp atomic_file.hpp)
    if(EXISTS "${SPHNS_EXPECTED_PREFIX}/include/sphns/core/${header}")
      message(FATAL_ERROR "the search-only build installed sphns/core/${header} (fmt-based)")
    endif()
  endforeach()
  # Without COMPONENTS: what the build installed, the search.
  find_package(sphns CONFIG REQUIRED)
  if(NOT sphns_search_FOUND OR DEFINED sphns_sph_FOUND)
    message(FATAL_ERROR "find_package(sphns) from a search-only build must mean the search alone")
  endif()
endif()

sphns_consumer_program(main.cpp sphns::search)
