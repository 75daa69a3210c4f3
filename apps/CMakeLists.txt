add_subdirectory(sphns)
