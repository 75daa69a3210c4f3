# Helpers of the CLI test drivers run_cli.cmake and simd_cli.cmake.

# sphns_require_variables(<script> <var>...): fails unless each -D<var>= was given.
function(sphns_require_variables script)
  foreach(var IN LISTS ARGN)
    if(NOT DEFINED ${var})
      message(FATAL_ERROR "${script}: ${var} is not set")
    endif()
  endforeach()
endfunction()

# sphns_version(<program> <out_version> <out_target> <out_available> [<arg>...]): runs
# `<program> [<arg>...] --version` and parses its line
#   sphns VERSION (SIMD: TARGET; available targets: A, B, ...)
# into the version, the target the kernels run on and the list of available targets. Fails
# unless the program exits 0 and prints exactly that one line.
function(sphns_version program out_version out_target out_available)
  string(REPLACE ";" " " shown "${program} ${ARGN} --version")
  execute_process(COMMAND "${program}" ${ARGN} --version RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc STREQUAL "0" OR NOT err STREQUAL "")
    message(FATAL_ERROR "${shown}: exit ${rc}, stderr '${err}'")
  endif()
  if(NOT out MATCHES
     "^sphns ([0-9]+\\.[0-9]+\\.[0-9]+) \\(SIMD: ([A-Za-z0-9_]+); available targets: ([A-Za-z0-9_, ]+)\\)\n$")
    message(FATAL_ERROR "${shown}: unexpected output '${out}'")
  endif()
  string(REPLACE ", " ";" available "${CMAKE_MATCH_3}")
  set(${out_version} "${CMAKE_MATCH_1}" PARENT_SCOPE)
  set(${out_target} "${CMAKE_MATCH_2}" PARENT_SCOPE)
  set(${out_available} "${available}" PARENT_SCOPE)
endfunction()
