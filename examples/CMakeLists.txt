# Example programs for library users (docs/mpi.md), each run by a test.
add_subdirectory(mpi_search)
