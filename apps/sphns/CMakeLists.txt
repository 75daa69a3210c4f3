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
# The tools the commands run (apps/sphns/plots.hpp): found in the source tree by a build-tree
# program, in <prefix>/share/sphns/tools/sphns_tools by an installed one.
target_compile_definitions(sphns_cli PRIVATE
                           SPHNS_SOURCE_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools/sphns_tools")
install(TARGETS sphns_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The tools package, and the experiments the surge-front plot compares with, where the tools
# look for them (sphns_tools/../../validation/experiments).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/sphns_tools DESTINATION ${CMAKE_INSTALL_DATADIR}/sphns/tools
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/validation/experiments
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sphns/validation)
