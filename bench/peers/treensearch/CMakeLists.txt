# TreeNSearch (a peer, not part of sphns) against sphns sorted-cells, in one process
# (treensearch_vs_sphns.cpp). A project of its own, outside the sphns build and CI: it needs a
# checkout of TreeNSearch (https://github.com/InteractiveComputerGraphics/TreeNSearch; measured:
# commit 61cf111f) and an installed sphns search package. From the repository root:
#   cmake -S . -B build/search-only -DCMAKE_BUILD_TYPE=Release -DSPHNS_SEARCH_ONLY=ON \
#         -DCMAKE_INSTALL_PREFIX=build/search-only/install
#   cmake --build build/search-only && cmake --install build/search-only
#   cmake -S bench/peers/treensearch -B build/treensearch -DCMAKE_BUILD_TYPE=Release \
#         -DCMAKE_PREFIX_PATH=$PWD/build/search-only/install -DTNS_DIR=<checkout>/TreeNSearch
#   cmake --build build/treensearch && build/treensearch/treensearch_vs_sphns --rounds 9
cmake_minimum_required(VERSION 3.25)
project(treensearch_vs_sphns LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(TNS_DIR "" CACHE PATH "The TreeNSearch/ folder of a TreeNSearch checkout")
if(NOT EXISTS "${TNS_DIR}/source/TreeNSearch.cpp")
  message(FATAL_ERROR "TNS_DIR='${TNS_DIR}' holds no source/TreeNSearch.cpp: give -DTNS_DIR=<checkout>/TreeNSearch")
endif()
# The sphns sources, for the point generators of the cases layer (not in a search-only install).
get_filename_component(SPHNS_SRC ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)

find_package(OpenMP REQUIRED)
find_package(sphns CONFIG REQUIRED COMPONENTS search)

# TreeNSearch, with the flags of its own CMakeLists (GNU: -march=native -mavx
# -Wno-ignored-attributes, OpenMP, C++17) and the Release -O3 -DNDEBUG.
add_library(TreeNSearch STATIC ${TNS_DIR}/source/TreeNSearch.cpp tns_runner.cpp)
target_include_directories(TreeNSearch PRIVATE ${TNS_DIR}/source ${TNS_DIR}/extern
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(TreeNSearch PRIVATE -march=native -mavx -Wno-ignored-attributes)
target_compile_features(TreeNSearch PRIVATE cxx_std_17)
set_target_properties(TreeNSearch PROPERTIES CXX_EXTENSIONS OFF)
target_link_libraries(TreeNSearch PUBLIC OpenMP::OpenMP_CXX)

# make_dam_break and make_jittered_lattice, compiled as the sphns build compiles them
# (-ffp-contract=off), so that the points are those of bench/search_bench.cpp.
file(COPY ${SPHNS_SRC}/include/sphns/cases/dam_break.hpp
          ${SPHNS_SRC}/include/sphns/cases/point_cloud.hpp
     DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/cases_include/sphns/cases)
add_executable(treensearch_vs_sphns treensearch_vs_sphns.cpp ${SPHNS_SRC}/src/cases/dam_break.cpp)
set_source_files_properties(${SPHNS_SRC}/src/cases/dam_break.cpp PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(treensearch_vs_sphns PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/cases_include
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(treensearch_vs_sphns PRIVATE cxx_std_20)
target_link_libraries(treensearch_vs_sphns PRIVATE sphns::search TreeNSearch OpenMP::OpenMP_CXX)
