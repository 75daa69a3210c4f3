# `mpirun -np P sphns run` against the serial run (issue 13): for P = 1 to 4, the paper's dam
# break over 500 steps and the periodic Taylor-Green vortex over 500 steps give a checkpoint
# (every particle's position, velocity, density, pressure), series and probes byte-identical to
# the serial run's (tests/mpi/compare_runs.sh). Under the sanitizers (10x slower) the dam break
# runs at twice the spacing (a quarter of the particles), still 500 steps.
if(NOT TARGET sphns_cli)
  return()
endif()
set(_sphns $<TARGET_FILE:sphns_cli>)
set(_compare ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.sh)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/runs)
set(_quiet --set output.vtk=false --set "output.progress=\"off\"" --set threads=1)
if(CMAKE_CXX_FLAGS MATCHES "fsanitize")
  set(_dam_spacing 0.08)
else()
  set(_dam_spacing 0.04)
endif()
# name -> arguments of `sphns run`
set(_case_dam_break --set time.end=0.05 --set output.interval=0.025 --set case.spacing=${_dam_spacing}
    ${_quiet})
set(_case_taylor_green ${PROJECT_SOURCE_DIR}/docs/validation/taylor_green.toml
    --set case.spacing=0.04 --set time.end=1.1 ${_quiet})
foreach(case IN ITEMS dam_break taylor_green)
  add_test(NAME mpi.run.${case}.serial
           COMMAND ${_sphns} run ${_case_${case}} --set "output.directory=\"${_out}/${case}_serial\"")
  set_tests_properties(mpi.run.${case}.serial PROPERTIES
    LABELS "mpi" TIMEOUT 300 FIXTURES_SETUP mpi_${case}_serial
    ENVIRONMENT "${SPHNS_MPI_TEST_ENVIRONMENT}")
  foreach(ranks IN ITEMS 1 2 3 4)
    add_test(NAME mpi.run.${case}.np${ranks}
             COMMAND bash ${_compare} ${MPIEXEC_EXECUTABLE} ${ranks} ${_sphns}
                     ${_out}/${case}_serial ${_out}/${case}_np${ranks} ${_case_${case}})
    set_tests_properties(mpi.run.${case}.np${ranks} PROPERTIES
      LABELS "mpi" TIMEOUT 600 PROCESSORS 2 FIXTURES_REQUIRED mpi_${case}_serial
      ENVIRONMENT "${SPHNS_MPI_TEST_ENVIRONMENT}")
  endforeach()
endforeach()

# Resumed on another number of ranks, with .pvtp snapshots (tests/mpi/resume_runs.sh).
add_test(NAME mpi.run.dam_break.resume_on_other_ranks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_runs.sh ${MPIEXEC_EXECUTABLE} ${_sphns}
                 ${_out}/dam_break_serial ${_out}/dam_break_resumed 0.025 0.05 ${_case_dam_break})
set_tests_properties(mpi.run.dam_break.resume_on_other_ranks PROPERTIES
  LABELS "mpi" TIMEOUT 600 PROCESSORS 2 FIXTURES_REQUIRED mpi_dam_break_serial
  ENVIRONMENT "${SPHNS_MPI_TEST_ENVIRONMENT}")

# Errors and a signal end every rank with a message naming the rank (tests/mpi/error_runs.sh).
add_test(NAME mpi.run.errors_end_every_rank
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/error_runs.sh ${MPIEXEC_EXECUTABLE} ${_sphns}
                 ${_out}/errors)
set_tests_properties(mpi.run.errors_end_every_rank PROPERTIES
  LABELS "mpi" TIMEOUT 900 PROCESSORS 2 ENVIRONMENT "${SPHNS_MPI_TEST_ENVIRONMENT}")
