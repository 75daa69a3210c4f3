# The distributed domain: one GoogleTest program with its own MPI main, run under
# mpirun on 1 to 4 ranks (oversubscribed: the CI machine may have fewer cores).
if(NOT SPHNS_WITH_MPI)
  message(STATUS "tests/mpi skipped: SPHNS_WITH_MPI is OFF")
  return()
endif()

add_executable(mpi_tests mpi_main.cpp domain_test.cpp halo_test.cpp)
target_link_libraries(mpi_tests PRIVATE sphns::run sphns_warnings GTest::gtest)

foreach(ranks IN ITEMS 1 2 3 4)
  add_test(NAME mpi.domain.np${ranks}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                   ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_tests> ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi.domain.np${ranks} PROPERTIES
    LABELS "mpi" TIMEOUT 180 PROCESSORS ${ranks}
    ENVIRONMENT "${SPHNS_MPI_TEST_ENVIRONMENT}")
endforeach()

include(run_tests.cmake)
