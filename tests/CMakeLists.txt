find_package(GTest REQUIRED)
include(GoogleTest)

# One folder per part of the project; each adds its own test executables.
add_subdirectory(search)    # neighbour-search conformance (issue 2)
add_subdirectory(cli)       # the sphns program (issues 2, 3)
add_subdirectory(consumer)  # find_package(sphns) against an install
add_subdirectory(sph)       # kernels, solver, validation (issue 3)
