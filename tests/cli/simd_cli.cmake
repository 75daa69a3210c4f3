# Checks of `sphns --version` and `sphns --simd TARGET ...`. Invoked by CTest as
#   cmake -DPROGRAM=... -DWORK_DIR=... -DMODE=version|compare|run "-DARGS=a;b;..." [...] -P simd_cli.cmake
#
# MODE version: `sphns ARGS --version` exits 0 and prints the one line
#               `sphns VERSION (SIMD: T; available targets: ...)`, VERSION as given, T one of
#               the available targets: EXPECT_TARGET if given, else the first (the best).
# MODE compare: `sphns ARGS --summary --output default.csv` and the same with
#               `--simd EXPECT_TARGET` before ARGS write byte-identical pair files holding at
#               least one pair; the summaries name the default target (as `sphns --version`
#               does) and EXPECT_TARGET. With CLOUD=DIM;COUNT;SIDE, `--input cloud.csv` is
#               appended to ARGS: COUNT points of fixed pseudo-random coordinates (4 decimals)
#               in [0, SIDE)^DIM, written to WORK_DIR first.
# MODE run:     `sphns ARGS --set output.directory=WORK_DIR/out` (ARGS holding `run`) exits 0
#               and out/summary.json names in "simd" EXPECT_TARGET if given, else the default.
#
# The word FALLBACK in ARGS and EXPECT_TARGET stands for the last target `sphns --version` lists:
# Highway's portable one (EMU128, or SCALAR where Highway was built without EMU128), compiled
# into every build and run on every CPU.

cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/cli_driver.cmake)

sphns_require_variables(simd_cli.cmake PROGRAM WORK_DIR MODE)
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# The target a plain run uses, the ones offered and the portable one.
sphns_version("${PROGRAM}" version default_target available)
list(GET available -1 fallback)
list(TRANSFORM ARGS REPLACE "^FALLBACK$" "${fallback}")
if(EXPECT_TARGET STREQUAL "FALLBACK")
  set(EXPECT_TARGET "${fallback}")
endif()

# Runs `sphns <arg>...` in WORK_DIR and fails unless it exits 0; its stdout in `out`.
function(run_ok out)
  string(REPLACE ";" " " shown "${ARGN}")
  message(STATUS "command: sphns ${shown}")
  execute_process(COMMAND "${PROGRAM}" ${ARGN} WORKING_DIRECTORY "${WORK_DIR}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE err)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "sphns ${shown}: exit ${rc}, expected 0\n${err}")
  endif()
  set(${out} "${stdout}" PARENT_SCOPE)
endfunction()

# Fails unless member `key` of the JSON text `json` equals `want`.
function(expect_json json key want what)
  string(JSON got ERROR_VARIABLE error GET "${json}" ${key})
  if(error)
    message(FATAL_ERROR "${what}: ${error}")
  elseif(NOT got STREQUAL want)
    message(FATAL_ERROR "${what}: ${key} = '${got}', expected '${want}'")
  endif()
endfunction()

# Writes `count` points in [0, side)^dim, one per line, from a fixed linear congruential
# sequence (glibc's constants), so that the file is the same on every machine.
function(write_cloud file dim count side)
  set(seed 12345)
  set(text "")
  foreach(i RANGE 1 ${count})
    set(fields "")
    foreach(axis RANGE 1 ${dim})
      math(EXPR seed "(${seed} * 1103515245 + 12345) % 2147483648")
      math(EXPR v "(${seed} / 1024) % (${side} * 10000)")  # the high bits: the low ones cycle
      math(EXPR whole "${v} / 10000")
      math(EXPR frac "${v} % 10000 + 10000")  # zero-padded to 4 digits below
      string(SUBSTRING "${frac}" 1 4 frac)
      list(APPEND fields "${whole}.${frac}")
    endforeach()
    list(JOIN fields "," line)
    string(APPEND text "${line}\n")
  endforeach()
  file(WRITE "${file}" "${text}")
endfunction()

string(REPLACE ";" " " shown "${ARGS}")
if(MODE STREQUAL "version")
  sphns_version("${PROGRAM}" got target offered ${ARGS})
  if(NOT got STREQUAL VERSION)
    message(FATAL_ERROR "sphns --version: version ${got}, expected ${VERSION}")
  endif()
  list(GET offered 0 best)
  if(EXPECT_TARGET)
    set(best "${EXPECT_TARGET}")
  endif()
  if(NOT target STREQUAL best OR NOT target IN_LIST offered)
    message(FATAL_ERROR "sphns ${shown} --version: SIMD ${target}, expected ${best} of [${offered}]")
  endif()
elseif(MODE STREQUAL "compare")
  if(CLOUD)
    write_cloud("${WORK_DIR}/cloud.csv" ${CLOUD})
    list(APPEND ARGS --input "${WORK_DIR}/cloud.csv")
  endif()
  run_ok(plain ${ARGS} --summary --output "${WORK_DIR}/default.csv")
  run_ok(forced --simd ${EXPECT_TARGET} ${ARGS} --summary --output "${WORK_DIR}/forced.csv")
  expect_json("${plain}" simd "${default_target}" "the default run")
  expect_json("${forced}" simd "${EXPECT_TARGET}" "the --simd ${EXPECT_TARGET} run")
  string(JSON pairs GET "${plain}" pairs)
  if(pairs LESS 1)
    message(FATAL_ERROR "no pairs: the comparison would prove nothing")
  endif()
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${WORK_DIR}/default.csv"
                          "${WORK_DIR}/forced.csv" RESULT_VARIABLE differ)
  if(NOT differ EQUAL 0)
    message(FATAL_ERROR "the pairs of ${default_target} and ${EXPECT_TARGET} differ: "
                        "${WORK_DIR}/default.csv, ${WORK_DIR}/forced.csv")
  endif()
elseif(MODE STREQUAL "run")
  run_ok(ignored ${ARGS} --set "output.directory=\"${WORK_DIR}/out\"")
  file(READ "${WORK_DIR}/out/summary.json" summary)
  set(want "${default_target}")
  if(EXPECT_TARGET)
    set(want "${EXPECT_TARGET}")
  endif()
  expect_json("${summary}" simd "${want}" "summary.json")
else()
  message(FATAL_ERROR "simd_cli.cmake: unknown MODE '${MODE}'")
endif()
