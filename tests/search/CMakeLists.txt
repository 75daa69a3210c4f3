add_executable(search_tests
  conformance_test.cpp
  cell_grid_test.cpp
  verlet_refresh_test.cpp
  params_test.cpp
  periodic_test.cpp
  sorted_cells_test.cpp
  simd_targets_test.cpp
  spatial_order_test.cpp
  point_sets_test.cpp
  defaults_test.cpp
  options_test.cpp
  radii_test.cpp
  layouts_test.cpp
)
target_link_libraries(search_tests PRIVATE sphns::search sphns::cases sphns_warnings GTest::gtest_main)
# Passive OpenMP waiting: the 2-thread cases must not spin against a loaded CI machine.
sphns_gtests(search_tests SHARDS 6 TIMEOUT 1500 ENVIRONMENT "OMP_WAIT_POLICY=passive")
