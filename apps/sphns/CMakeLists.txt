find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(sphns_cli main.cpp neighbours_command.cpp run_command.cpp study_command.cpp)
set_target_properties(sphns_cli PROPERTIES OUTPUT_NAME sphns)
target_link_libraries(sphns_cli PRIVATE sphns::sphns sphns_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
# `sphns --version` prints the project version (as the Python package's __version__ does).
target_compile_definitions(sphns_cli PRIVATE SPHNS_VERSION="${PROJECT_VERSION}")
install(TARGETS sphns_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
