# Google Benchmark programs (Debian: libbenchmark-dev). nanoflann (libnanoflann-dev) is an optional
# peer built into the same program, so that both are measured in one run on the same machine.
# The solver benchmark (no Google Benchmark needed): search configurations timed side by side,
# interleaved, inside the running solver.
add_executable(sphns_solver_bench solver_bench.cpp)
target_link_libraries(sphns_solver_bench PRIVATE sphns::sphns sphns_warnings)
# The same case in single precision (Solver<2, float>): ms per step and pair loop.
add_executable(sphns_float_step_bench float_step_bench.cpp)
target_link_libraries(sphns_float_step_bench PRIVATE sphns::sphns sphns_warnings)

# Ordered against shuffled inputs of sorted-cells and sorted-verlet, interleaved.
add_executable(sphns_order_bench order_bench.cpp)
target_link_libraries(sphns_order_bench PRIVATE sphns::search sphns::cases sphns_warnings)
add_executable(sphns_radii_bench radii_bench.cpp)
target_link_libraries(sphns_radii_bench PRIVATE sphns::search sphns::cases sphns_warnings)
# A geometry case's fill: an STL mesh of 10^5 triangles read, made a solid and filled.
add_executable(sphns_geometry_bench geometry_bench.cpp)
target_link_libraries(sphns_geometry_bench PRIVATE sphns::cases sphns_warnings)

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "sphns: Google Benchmark not found; the benchmarks are not built")
  return()
endif()

option(SPHNS_BENCH_NANOFLANN "Measure nanoflann beside the sphns methods when it is found" ON)

add_executable(sphns_search_bench search_bench.cpp dam_break_state.cpp)
target_link_libraries(sphns_search_bench PRIVATE sphns::sphns sphns_warnings benchmark::benchmark)

if(SPHNS_BENCH_NANOFLANN)
  find_package(nanoflann QUIET)
  if(nanoflann_FOUND)
    target_link_libraries(sphns_search_bench PRIVATE nanoflann::nanoflann)
    target_compile_definitions(sphns_search_bench PRIVATE SPHNS_BENCH_HAVE_NANOFLANN=1)
    message(STATUS "sphns: benchmarking nanoflann ${nanoflann_VERSION} as a peer")
  else()
    message(STATUS "sphns: nanoflann not found; the benchmark runs without the k-d tree peer")
  endif()
endif()
