# The layers of sphns, bottom up, and what each may use (docs/architecture.md). A layer is a
# folder (include/sphns/<layer>, src/<layer>) and one library, sphns_<layer>; it includes and
# links only the layers listed for it. Read by CMakeLists.txt (sphns_add_layer checks the links)
# and by cmake/check_layers.cmake (the test layers.includes checks every #include).
#   core    errors, timing, text, files, checksums, the (dimension, precision) list
#   search  the neighbour search
#   mpi     the distributed search domain (with MPI)
#   cases   point clouds of the built-in cases
#   sph     the solver: particles, parameters, kernels, pair terms, integration
#   io      particle files: CSV points in, VTK snapshots out
#   run     the configuration keys and their table, the run driver, checkpoints, probes,
#           summary, the decomposed solver (with MPI)
#   study   the paper's sensitivity study (internal to the program, not installed)
set(SPHNS_LAYERS core search mpi cases sph io run study)
set(SPHNS_LAYER_USES_core "")
set(SPHNS_LAYER_USES_search core)
set(SPHNS_LAYER_USES_mpi core search)
set(SPHNS_LAYER_USES_cases core search)
set(SPHNS_LAYER_USES_sph core search cases)
set(SPHNS_LAYER_USES_io core search cases sph)
set(SPHNS_LAYER_USES_run core search mpi cases sph io)
set(SPHNS_LAYER_USES_study core search mpi cases sph io run)
# The Python package's sources (python/src) bind the search alone.
set(SPHNS_LAYER_USES_python core search)
