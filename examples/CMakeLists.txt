# Example programs for library users, each run by a test: the README's search example, and with
# MPI a distributed search (docs/mpi.md).
add_subdirectory(search_basics)
if(SPHNS_WITH_MPI)
  add_subdirectory(mpi_search)
endif()
