# A distributed neighbour search with sphns::mpi::Domain (docs/mpi.md, "The distributed domain
# (library)"): distribute a point cloud, exchange halos, search locally, check against brute force.
add_executable(mpi_search mpi_search.cpp)
target_link_libraries(mpi_search PRIVATE sphns::mpi $<BUILD_INTERFACE:sphns_warnings>)

if(SPHNS_BUILD_TESTS)
  add_test(NAME mpi.example.mpi_search
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 3 --oversubscribe
                   ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_search> ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi.example.mpi_search PROPERTIES
    LABELS "mpi" TIMEOUT 180 PROCESSORS 3
    ENVIRONMENT "${SPHNS_MPI_TEST_ENVIRONMENT}"
    PASS_REGULAR_EXPRESSION "mpi_search: [0-9]+ pairs, as brute force")
endif()
