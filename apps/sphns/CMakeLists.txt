find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(sphns_cli main.cpp neighbours_command.cpp run_command.cpp study_command.cpp
                         interrupt.cpp machine.cpp plots.cpp mpi_session.cpp)
set_target_properties(sphns_cli PROPERTIES OUTPUT_NAME sphns)
target_link_libraries(sphns_cli PRIVATE sphns::sphns sphns::study sphns_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
# `mpirun -np P sphns run` (apps/sphns/mpi_session.cpp) when the build has MPI.
if(SPHNS_WITH_MPI)
  target_compile_definitions(sphns_cli PRIVATE SPHNS_WITH_MPI=1)
endif()
# The plotting scripts the commands run (apps/sphns/plots.hpp): found in the source tree by a
# build-tree program, in <prefix>/share/sphns/scripts by an installed one.
target_compile_definitions(sphns_cli PRIVATE SPHNS_SOURCE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
install(TARGETS sphns_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_study.py
                 ${PROJECT_SOURCE_DIR}/scripts/plot_dam_break_front.py
                 ${PROJECT_SOURCE_DIR}/scripts/validate_dam_break_pressure.py
                 ${PROJECT_SOURCE_DIR}/scripts/validate_taylor_green.py
                 ${PROJECT_SOURCE_DIR}/scripts/validate_poiseuille.py
                 ${PROJECT_SOURCE_DIR}/scripts/validate_still_tank.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sphns/scripts)
# The module the scripts import, beside them.
install(FILES ${PROJECT_SOURCE_DIR}/scripts/validation_common.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sphns/scripts)
# The experiments the surge-front plot compares with, where the script looks for them
# (scripts/../docs/validation/experiments).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/validation/experiments
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sphns/docs/validation)
