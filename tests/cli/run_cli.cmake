# Runs `sphns` once (or twice) and checks the outcome. Invoked by CTest as
#   cmake -DPROGRAM=... -DWORK_DIR=... -DMODE=pairs|summary|text|error "-DARGS=a;b;..." [...] -P run_cli.cmake
#
# MODE pairs:   exit 0; the --output file equals EXPECTED_FILE byte for byte. The output path is
#               filled with a sentinel first, so the run must replace an existing file.
# MODE summary: exit 0; stdout is exactly one line holding one JSON object with every required
#               key, "simd" naming a target that `sphns --version` lists, and each KEY=VALUE of
#               SUMMARY_EXPECT holds (numbers compared numerically; KEY may be a path, box.0.1 =
#               element 1 of element 0 of member box; arrays and objects compare as JSON without
#               spaces).
# MODE text:    exit 0; stdout matches STDOUT_REGEX.
# MODE error:   run twice, with no file at the output path and with a sentinel there: each time
#               exit status 2, empty stdout, stderr "sphns: error: ..." matching ERROR_REGEX, the
#               output path untouched (absent / still the sentinel).
# Every mode: no other file (a left-over temporary file) appears in WORK_DIR.
#
# Empty values count as not given. WITH_OUTPUT (default ON) appends `--output OUTPUT_PATH`
# (default WORK_DIR/pairs.csv) to ARGS.
# NO_SENTINEL skips the sentinel run of MODE error (for output paths that cannot hold a file).
# MAKE_DIRECTORIES: directories (relative to WORK_DIR) created before the run.

cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/cli_driver.cmake)

sphns_require_variables(run_cli.cmake PROGRAM WORK_DIR MODE)
if(NOT DEFINED WITH_OUTPUT)
  set(WITH_OUTPUT ON)
endif()
if(NOT OUTPUT_PATH)
  set(OUTPUT_PATH "${WORK_DIR}/pairs.csv")
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
foreach(dir IN LISTS MAKE_DIRECTORIES)
  file(MAKE_DIRECTORY "${WORK_DIR}/${dir}")
endforeach()

set(command "${PROGRAM}" ${ARGS})
if(WITH_OUTPUT)
  list(APPEND command --output "${OUTPUT_PATH}")
endif()
set(sentinel "sentinel: must not be touched by a failed run\n")

set(failures "")
macro(fail text)
  string(APPEND failures "  - ${text}\n")
endmacro()

# Fails unless WORK_DIR holds exactly the files named (relative names).
function(check_work_dir)
  file(GLOB_RECURSE present RELATIVE "${WORK_DIR}" LIST_DIRECTORIES false "${WORK_DIR}/*")
  list(SORT present)
  set(wanted ${ARGN})
  list(SORT wanted)
  if(NOT "${present}" STREQUAL "${wanted}")
    set(failures "${failures}  - files in ${WORK_DIR}: [${present}], expected [${wanted}]\n"
        PARENT_SCOPE)
  endif()
endfunction()

function(run_program)
  execute_process(COMMAND ${command} WORKING_DIRECTORY "${WORK_DIR}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(rc "${rc}" PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

string(REPLACE ";" " " shown "${command}")
message(STATUS "command: ${shown}")

cmake_path(IS_PREFIX WORK_DIR "${OUTPUT_PATH}" NORMALIZE output_in_work_dir)
if(output_in_work_dir)
  cmake_path(RELATIVE_PATH OUTPUT_PATH BASE_DIRECTORY "${WORK_DIR}" OUTPUT_VARIABLE output_rel)
else()
  set(output_rel "")
endif()

if(MODE STREQUAL "error")
  if(ERROR_REGEX STREQUAL "")
    message(FATAL_ERROR "run_cli.cmake: MODE error needs ERROR_REGEX")
  endif()
  set(variants absent)
  if(WITH_OUTPUT AND NOT NO_SENTINEL)
    list(APPEND variants sentinel)
  endif()
  foreach(variant IN LISTS variants)
    if(variant STREQUAL "sentinel")
      file(WRITE "${OUTPUT_PATH}" "${sentinel}")
    endif()
    run_program()
    message(STATUS "[${variant}] exit ${rc}; stderr: ${err}")
    if(NOT rc STREQUAL "2")
      fail("[${variant}] exit status ${rc}, expected 2")
    endif()
    if(NOT out STREQUAL "")
      fail("[${variant}] stdout not empty: ${out}")
    endif()
    if(NOT err MATCHES "^sphns: error: ")
      fail("[${variant}] stderr does not start with 'sphns: error: ': ${err}")
    endif()
    if(NOT err MATCHES "${ERROR_REGEX}")
      fail("[${variant}] stderr does not match '${ERROR_REGEX}': ${err}")
    endif()
    if(variant STREQUAL "absent")
      if(EXISTS "${OUTPUT_PATH}" AND NOT IS_DIRECTORY "${OUTPUT_PATH}")
        fail("[absent] the failed run created ${OUTPUT_PATH}")
      endif()
      check_work_dir()
    else()
      file(READ "${OUTPUT_PATH}" now)
      if(NOT now STREQUAL sentinel)
        fail("[sentinel] the failed run changed ${OUTPUT_PATH}")
      endif()
      check_work_dir(${output_rel})
    endif()
  endforeach()
else()
  if(WITH_OUTPUT)
    file(WRITE "${OUTPUT_PATH}" "${sentinel}")
  endif()
  run_program()
  message(STATUS "exit ${rc}; stdout: ${out}; stderr: ${err}")
  if(NOT rc STREQUAL "0")
    fail("exit status ${rc}, expected 0; stderr: ${err}")
  endif()
  if(WITH_OUTPUT)
    check_work_dir(${output_rel})
  else()
    check_work_dir()
  endif()

  if(MODE STREQUAL "pairs")
    if(NOT EXPECTED_FILE)
      message(FATAL_ERROR "run_cli.cmake: MODE pairs needs EXPECTED_FILE")
    endif()
    execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${OUTPUT_PATH}" "${EXPECTED_FILE}"
                    RESULT_VARIABLE differ)
    if(NOT differ EQUAL 0)
      file(READ "${OUTPUT_PATH}" got)
      fail("${OUTPUT_PATH} differs from ${EXPECTED_FILE}; it holds:\n${got}")
    endif()
  elseif(MODE STREQUAL "summary")
    string(REGEX REPLACE "\n$" "" line "${out}")
    if(line STREQUAL "" OR line MATCHES "\n")
      fail("stdout is not exactly one line: '${out}'")
    endif()
    if(NOT line MATCHES "^{.*}$")
      fail("stdout is not one JSON object: '${out}'")
    endif()
    string(JSON type ERROR_VARIABLE json_error TYPE "${line}")
    if(json_error OR NOT type STREQUAL "OBJECT")
      fail("stdout is not a JSON object (${json_error}): '${out}'")
    else()
      foreach(key method dimension precision points queries pairs radius cell_size skin
                  build_seconds query_seconds distance_evaluations bytes filled_cells repeat)
        string(JSON value ERROR_VARIABLE key_error GET "${line}" ${key})
        if(key_error)
          fail("key '${key}' missing from the summary")
        endif()
      endforeach()
      # simd: the target that ran the kernels, one of those `sphns --version` lists.
      string(JSON simd ERROR_VARIABLE key_error GET "${line}" simd)
      sphns_version("${PROGRAM}" version target available)
      if(key_error)
        fail("key 'simd' missing from the summary")
      elseif(NOT simd IN_LIST available)
        fail("simd = '${simd}' is not one of the available targets [${available}]")
      endif()
      foreach(key build_seconds query_seconds)
        string(JSON value GET "${line}" ${key})
        if(NOT value MATCHES "^[0-9.eE+-]+$" OR value LESS 0)
          fail("${key} = '${value}' is not a number >= 0")
        endif()
      endforeach()
      foreach(item IN LISTS SUMMARY_EXPECT)
        string(FIND "${item}" "=" eq)
        string(SUBSTRING "${item}" 0 ${eq} key)
        math(EXPR start "${eq} + 1")
        string(SUBSTRING "${item}" ${start} -1 want)
        string(REPLACE "." ";" path "${key}")  # box.0.1: member box, element 0, element 1
        string(JSON value ERROR_VARIABLE key_error GET "${line}" ${path})
        string(REGEX REPLACE "[ \n]" "" value "${value}")  # an array as compact JSON: []
        if(key_error)
          fail("key '${key}' missing from the summary")
        elseif(want MATCHES "^-?[0-9.]+([eE][-+]?[0-9]+)?$" AND value MATCHES
                                                                "^-?[0-9.]+([eE][-+]?[0-9]+)?$")
          if(NOT value EQUAL want)
            fail("${key} = ${value}, expected ${want}")
          endif()
        elseif(NOT value STREQUAL want)
          fail("${key} = '${value}', expected '${want}'")
        endif()
      endforeach()
    endif()
  elseif(MODE STREQUAL "text")
    if(NOT out MATCHES "${STDOUT_REGEX}")
      fail("stdout does not match '${STDOUT_REGEX}': ${out}")
    endif()
  else()
    message(FATAL_ERROR "run_cli.cmake: unknown MODE '${MODE}'")
  endif()
endif()

if(NOT failures STREQUAL "")
  message(FATAL_ERROR "FAILED: ${shown}\n${failures}")
endif()
