# Tests of the points CSV reader (GoogleTest) and of the `sphns neighbours` program (CTest cases
# driven by run_cli.cmake; see its header for the modes and what each checks).

add_executable(csv_points_tests csv_points_test.cpp)
target_link_libraries(csv_points_tests PRIVATE sphns::sphns sphns_warnings GTest::gtest_main)
target_compile_definitions(csv_points_tests
                           PRIVATE SPHNS_CLI_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
sphns_gtests(csv_points_tests)

if(NOT TARGET sphns_cli)
  return()  # the program is not built (SPHNS_BUILD_APPS=OFF)
endif()

set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)

# sphns_cli_test(<name> MODE pairs|summary|text|error ARGS <arg>...
#                [EXPECTED_FILE <file>] [ERROR_REGEX <regex>] [STDOUT_REGEX <regex>]
#                [SUMMARY_EXPECT <key>=<value>...] [NO_OUTPUT] [NO_SENTINEL]
#                [OUTPUT_PATH <path>] [MAKE_DIRECTORIES <dir>...] [GROUP <group>])
# adds the CTest test cli.<group>.<name> (group `neighbours` unless given), run in its own folder
# under this build folder. ARGS follow `sphns`; `--output <work>/pairs.csv` is appended unless
# NO_OUTPUT.
function(sphns_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "NO_OUTPUT;NO_SENTINEL"
                        "MODE;EXPECTED_FILE;ERROR_REGEX;STDOUT_REGEX;OUTPUT_PATH;GROUP"
                        "ARGS;SUMMARY_EXPECT;MAKE_DIRECTORIES")
  if(NOT T_GROUP)
    set(T_GROUP neighbours)
  endif()
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${T_GROUP}.${name})
  set(flags "")
  if(T_NO_OUTPUT)
    list(APPEND flags -DWITH_OUTPUT=OFF)
  endif()
  if(T_NO_SENTINEL)
    list(APPEND flags -DNO_SENTINEL=ON)
  endif()
  # Passed one by one, quoted: list values (ARGS, ...) must reach the driver whole.
  add_test(NAME cli.${T_GROUP}.${name}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:sphns_cli> "-DWORK_DIR=${work}"
                   "-DMODE=${T_MODE}" "-DARGS=${T_ARGS}" "-DEXPECTED_FILE=${T_EXPECTED_FILE}"
                   "-DERROR_REGEX=${T_ERROR_REGEX}" "-DSTDOUT_REGEX=${T_STDOUT_REGEX}"
                   "-DOUTPUT_PATH=${T_OUTPUT_PATH}" "-DSUMMARY_EXPECT=${T_SUMMARY_EXPECT}"
                   "-DMAKE_DIRECTORIES=${T_MAKE_DIRECTORIES}" ${flags}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(cli.${T_GROUP}.${name} PROPERTIES TIMEOUT 60 LABELS cli)
endfunction()

set(all_methods brute-force verlet-list cell-list cell-verlet sorted-cells sorted-verlet auto)
# The method x precision matrices below check the program's glue, which is the same for every
# method (the factory takes the method at run time). Under the sanitizers, where each run starts
# a process at ~0.5 s, they use two methods, a plain and a Verlet one; search_tests check every
# method's code under the sanitizers.
set(matrix_methods ${all_methods})
if(SPHNS_TESTS_SANITIZED)
  set(matrix_methods brute-force sorted-verlet)
endif()
# method_arguments(<method> <out>): --method <method>, and a skin for the Verlet methods.
function(method_arguments method out)
  set(args --method ${method})
  if(method MATCHES "verlet")
    list(APPEND args --skin 0.5)
  endif()
  set(${out} ${args} PARENT_SCOPE)
endfunction()

# --- exact pair files, every method --------------------------------------------------------------
# small2d.csv / small3d.csv hold pairs exactly at the radius, which must not appear.
foreach(method IN LISTS matrix_methods)
  method_arguments(${method} method_args)
  foreach(precision double float)
    set(common neighbours --radius 1 ${method_args} --precision ${precision})
    sphns_cli_test(${method}.${precision}.2d_full MODE pairs
                   ARGS ${common} --input ${data}/small2d.csv
                   EXPECTED_FILE ${data}/small2d_full.expected.csv)
    sphns_cli_test(${method}.${precision}.3d_full MODE pairs
                   ARGS ${common} --input ${data}/small3d.csv
                   EXPECTED_FILE ${data}/small3d_full.expected.csv)
    sphns_cli_test(${method}.${precision}.2d_half MODE pairs
                   ARGS ${common} --input ${data}/small2d.csv --half
                   EXPECTED_FILE ${data}/small2d_half.expected.csv)
    sphns_cli_test(${method}.${precision}.3d_half MODE pairs
                   ARGS ${common} --input ${data}/small3d.csv --half
                   EXPECTED_FILE ${data}/small3d_half.expected.csv)
  endforeach()
  set(common neighbours --radius 1 ${method_args})
  sphns_cli_test(${method}.2d_moving5 MODE pairs
                 ARGS ${common} --input ${data}/small2d.csv --moving 5
                 EXPECTED_FILE ${data}/small2d_moving5.expected.csv)
  # The search object is reused: K builds after invalidate() and K steady-state queries.
  sphns_cli_test(${method}.3d_repeat3 MODE pairs
                 ARGS ${common} --input ${data}/small3d.csv --repeat 3
                 EXPECTED_FILE ${data}/small3d_full.expected.csv)
  sphns_cli_test(${method}.summary MODE summary NO_OUTPUT
                 ARGS ${common} --input ${data}/small2d.csv --summary
                 SUMMARY_EXPECT method=${method} dimension=2 precision=double points=9 queries=9
                                pairs=20 radius=1 repeat=1 list=full)
endforeach()

# Options that change how, not what: cell sides below, between and above rc; alpha; the paper's
# refresh policy; an explicit --dim; a small memory cap that the default grid still fits.
foreach(side 0.5 0.3 2.5)
  sphns_cli_test(cell-list.cell_size_${side} MODE pairs
                 ARGS neighbours --input ${data}/small2d.csv --radius 1 --method cell-list
                      --cell-size ${side}
                 EXPECTED_FILE ${data}/small2d_full.expected.csv)
  sphns_cli_test(sorted-cells.cell_size_${side}_threads2 MODE pairs
                 ARGS neighbours --input ${data}/small2d.csv --radius 1 --cell-size ${side}
                      --threads 2
                 EXPECTED_FILE ${data}/small2d_full.expected.csv)
  sphns_cli_test(cell-verlet.cell_size_${side} MODE pairs
                 ARGS neighbours --input ${data}/small3d.csv --radius 1 --method cell-verlet
                      --skin 0.25 --cell-size ${side}
                 EXPECTED_FILE ${data}/small3d_full.expected.csv)
endforeach()
foreach(method verlet-list cell-verlet)
  sphns_cli_test(${method}.alpha_paper_refresh MODE pairs
                 ARGS neighbours --input ${data}/small2d.csv --radius 1 --method ${method}
                      --alpha 1.3 --refresh paper --repeat 2
                 EXPECTED_FILE ${data}/small2d_full.expected.csv)
endforeach()
sphns_cli_test(cell-list.explicit_dim_small_cap MODE pairs
               ARGS neighbours --input ${data}/small3d.csv --radius 1 --method cell-list --dim 3
                    --max-memory 1
               EXPECTED_FILE ${data}/small3d_full.expected.csv)

# --- periodic domains -----------------------------------------------------------------------------
# periodic2d.csv: pairs across the x and y seams of the box [0, 10) x [0, 4), one pair exactly at
# the radius across the x seam (excluded); see the file's header.
set(box2d --box 0,10,0,4)
foreach(method IN LISTS matrix_methods)
  method_arguments(${method} method_args)
  foreach(precision double float)
    set(common neighbours --input ${data}/periodic2d.csv --radius 1 ${method_args} ${box2d}
               --precision ${precision})
    sphns_cli_test(periodic.${method}.${precision}.x_full MODE pairs
                   ARGS ${common} --periodic x EXPECTED_FILE ${data}/periodic2d_x_full.expected.csv)
    sphns_cli_test(periodic.${method}.${precision}.xy_half MODE pairs
                   ARGS ${common} --periodic x,y --half
                   EXPECTED_FILE ${data}/periodic2d_xy_half.expected.csv)
  endforeach()
endforeach()
sphns_cli_test(periodic.summary MODE summary NO_OUTPUT
               ARGS neighbours --input ${data}/periodic2d.csv --radius 1 --method cell-list
                    ${box2d} --periodic x --summary
               SUMMARY_EXPECT pairs=6 box.0.0=0 box.0.1=10 box.1.0=0 box.1.1=4 periodic.0=x)
sphns_cli_test(periodic.summary_box_only MODE summary NO_OUTPUT
               ARGS neighbours --input ${data}/periodic2d.csv --radius 1 --method brute-force
                    ${box2d} --summary
               SUMMARY_EXPECT pairs=2 box.1.1=4 periodic=[])
sphns_cli_test(periodic.summary_no_box MODE summary NO_OUTPUT
               ARGS neighbours --input ${data}/periodic2d.csv --radius 1 --summary
               SUMMARY_EXPECT pairs=2 box= periodic=[])

# --- summaries and the human-readable line -------------------------------------------------------
sphns_cli_test(summary.3d_float_half_moving MODE summary
               ARGS neighbours --input ${data}/small3d.csv --radius 1 --method cell-verlet
                    --alpha 1.5 --half --moving 3 --precision float --repeat 3 --summary
               SUMMARY_EXPECT method=cell-verlet dimension=3 precision=float points=8 queries=3
                              pairs=8 skin=0.5 cell_size=1.5 refresh=safe repeat=3 list=half)
sphns_cli_test(summary.not_applicable_keys_null MODE summary NO_OUTPUT
               ARGS neighbours --input ${data}/small2d.csv --radius 1 --method brute-force
                    --summary
               SUMMARY_EXPECT skin= cell_size= filled_cells= distance_evaluations=36 pairs=20)
# 1e39 overflows float but not double: the same file is accepted in double.
sphns_cli_test(summary.overflow_float_file_in_double MODE summary NO_OUTPUT
               ARGS neighbours --input ${data}/overflow_float.csv --radius 1 --method brute-force
                    --summary
               SUMMARY_EXPECT points=3 pairs=2 precision=double)
sphns_cli_test(text.default_sorted_cells MODE text NO_OUTPUT
               ARGS neighbours --input ${data}/small2d.csv --radius 1
               STDOUT_REGEX "^sorted-cells, 2D double: 9 points, 9 queries, 20 pairs \\(full list\\)")
sphns_cli_test(text.with_output MODE text
               ARGS neighbours --input ${data}/small2d.csv --radius 1 --half
               STDOUT_REGEX "wrote 10 pairs to ")

# A radius per point (--radii: the header's column h, between x and y): the pairs of each rule,
# with pairs exactly at their radius left out (strict bound).
foreach(rule gather scatter max mean)
  sphns_cli_test(radii_${rule} MODE pairs
                 ARGS neighbours --input ${data}/radii2d.csv --radii h --radius-rule ${rule}
                 EXPECTED_FILE ${data}/radii2d_${rule}_pairs.csv)
endforeach()
# --- bad input: exit 2, a message that says what and where, no output file -----------------------
set(ok2d neighbours --input ${data}/small2d.csv)
function(bad name regex)
  sphns_cli_test(error.${name} MODE error ERROR_REGEX "${regex}" ARGS ${ARGN})
endfunction()
# The file.
bad(missing_file [[cannot open '.*no_such_file\.csv': No such file or directory]]
    neighbours --input ${data}/no_such_file.csv --radius 1)
bad(input_is_directory [[cannot read '.*data': it is a directory]]
    neighbours --input ${data} --radius 1)
bad(non_numeric_field [[bad_field\.csv:5: column 2: 'abc' is not a number]]
    neighbours --input ${data}/bad_field.csv --radius 1)
bad(wrong_column_count [[bad_columns\.csv:6: 3 columns, expected 2 as on line 2]]
    neighbours --input ${data}/bad_columns.csv --radius 1)
bad(empty_field [[empty_field\.csv:4: column 1: empty field]]
    neighbours --input ${data}/empty_field.csv --radius 1)
bad(nan_coordinate [[nan\.csv:3: column 2: 'nan' is not a finite number]]
    neighbours --input ${data}/nan.csv --radius 1)
bad(infinite_coordinate [[inf\.csv:2: column 1: '-inf' is not a finite number]]
    neighbours --input ${data}/inf.csv --radius 1)
bad(overflow_double [[overflow_double\.csv:3: column 1: '1e400' overflows double]]
    neighbours --input ${data}/overflow_double.csv --radius 1)
bad(overflow_float [[overflow_float\.csv:3: column 1: '1e39' overflows float]]
    neighbours --input ${data}/overflow_float.csv --radius 1 --precision float)
bad(no_points [[empty\.csv: no points]]
    neighbours --input ${data}/empty.csv --radius 1)
bad(header_only [[header_only\.csv: no points \(only a header on line 1\)]]
    neighbours --input ${data}/header_only.csv --radius 1)
bad(one_column [[one_column\.csv:1: 1 column; a points file has 2]]
    neighbours --input ${data}/one_column.csv --radius 1)
bad(four_columns [[four_columns\.csv:1: 4 columns; a points file has 2]]
    neighbours --input ${data}/four_columns.csv --radius 1)
bad(late_header [[late_header\.csv:3: column 1: 'x' is not a number]]
    neighbours --input ${data}/late_header.csv --radius 1)
# The radius.
bad(radius_zero [[--radius must be > 0 \(got 0\)]] ${ok2d} --radius 0)
bad(radius_negative [[--radius must be > 0 \(got -1\)]] ${ok2d} --radius -1)
bad(radius_not_a_number [[--radius: 'abc' is not a number]] ${ok2d} --radius abc)
bad(radius_trailing_junk [[--radius: '1x' is not a number]] ${ok2d} --radius 1x)
bad(radius_nan [[--radius: 'nan' is not a finite number]] ${ok2d} --radius nan)
bad(radius_overflows_float [[--radius 1e\+39 is out of the range of float]]
    ${ok2d} --radius 1e39 --precision float)
bad(radius_missing [[--radius is required]] ${ok2d})
bad(input_missing [[--input is required]] neighbours --radius 1)
# Cells and skins.
bad(cell_size_negative [[--cell-size must be >= 0 \(got -0.5]] ${ok2d} --radius 1 --cell-size -0.5)
bad(cell_size_not_a_number [[--cell-size: 'big' is not a number]]
    ${ok2d} --radius 1 --cell-size big)
bad(alpha_below_one [[--alpha must be >= 1 \(alpha = rv / rc; got 0.5\)]]
    ${ok2d} --radius 1 --method verlet-list --alpha 0.5)
bad(alpha_one_verlet [[--method cell-verlet keeps Verlet lists and needs a skin > 0.*got skin 0]]
    ${ok2d} --radius 1 --method cell-verlet --alpha 1)
bad(verlet_list_no_skin [[--method verlet-list keeps Verlet lists and needs a skin > 0: give --skin]]
    ${ok2d} --radius 1 --method verlet-list)
bad(cell_verlet_no_skin [[--method cell-verlet keeps Verlet lists and needs a skin > 0]]
    ${ok2d} --radius 1 --method cell-verlet)
bad(skin_negative [[--skin must be >= 0 \(got -0.1\)]]
    ${ok2d} --radius 1 --method verlet-list --skin -0.1)
bad(skin_and_alpha [[--skin excludes --alpha]]
    ${ok2d} --radius 1 --method verlet-list --skin 0.5 --alpha 1.5)
# Memory: the library's ResourceLimit message, under an explicit and under the default cap;
# --max-memory is the former name of --memory-limit (an alias).
bad(max_memory_exceeded [[cell grid: cell size 0.01 .*above the memory limit of 1 MiB.*--memory-limit]]
    ${ok2d} --method cell-list --radius 1 --cell-size 0.01 --memory-limit 1)
bad(default_memory_cap [[cell grid: cell size 0.0003 .*above the memory limit of 4096 MiB]]
    ${ok2d} --method cell-list --radius 0.1 --cell-size 0.0003)
bad(max_memory_zero [[--memory-limit must be a positive number of MiB]]
    ${ok2d} --radius 1 --max-memory 0)
# Points whose box is wider than the largest double: the grid methods refuse it by name (a box
# of +-1e300 is coarsened instead: SortedCells.HugeExtents* in tests/search).
foreach(method sorted-cells cell-list)
  bad(huge_extent_${method} [[the box around the points, \[.*\] on axis 0, is wider than the largest double]]
      neighbours --input ${data}/huge_extent2d.csv --radius 1 --method ${method})
endforeach()
# Radii: a radius above --radius names its line; a missing column, a negative radius, half lists
# with an asymmetric rule and a method without radii are refused by name.
bad(radius_above_bound [[radii2d\.csv:7: radius 1 \(column 'h'\) is above --radius 0\.75]]
    neighbours --input ${data}/radii2d.csv --radii h --radius 0.75)
bad(radii_column_missing [[radii2d\.csv:2: the header has no column 'r']]
    neighbours --input ${data}/radii2d.csv --radii r)
bad(radii_half_gather [[half lists need a symmetric radius rule]]
    neighbours --input ${data}/radii2d.csv --radii h --half)
bad(radii_cell_list [[method cell-list takes no radius per point]]
    neighbours --input ${data}/radii2d.csv --radii h --method cell-list)
bad(radius_missing_radii_file [[--radius is required \(or --radii COLUMN]]
    neighbours --input ${data}/radii2d.csv)
# Queries, dimension, repeat and the other options.
bad(moving_zero [[--moving 0 is out of range: .*small2d\.csv has 9 points]]
    ${ok2d} --radius 1 --moving 0)
bad(moving_too_many [[--moving 10 is out of range: .*N must be between 1 and 9]]
    ${ok2d} --radius 1 --moving 10)
bad(moving_negative [[--moving: '-1' is not a non-negative integer]] ${ok2d} --radius 1 --moving -1)
bad(moving_not_integer [[--moving: '2.5' is not a non-negative integer]]
    ${ok2d} --radius 1 --moving 2.5)
bad(unknown_option [[--frobnicate]] ${ok2d} --radius 1 --frobnicate)
bad(stray_argument [[not expected: .*extra]] ${ok2d} --radius 1 extra)
bad(dim_four [[--dim: '4' is not 2 or 3]] ${ok2d} --radius 1 --dim 4)
bad(dim_disagrees [[--dim 3 disagrees with .*small2d\.csv, which has 2 columns]]
    ${ok2d} --radius 1 --dim 3)
bad(repeat_zero [[--repeat must be between 1 and]] ${ok2d} --radius 1 --repeat 0)
bad(repeat_not_integer [[--repeat: 'many' is not a non-negative integer]]
    ${ok2d} --radius 1 --repeat many)
bad(method_unknown [[--method: unknown search method 'kd-tree']]
    ${ok2d} --radius 1 --method kd-tree)
bad(precision_unknown [[--precision: 'half' is not float or double]]
    ${ok2d} --radius 1 --precision half)
bad(refresh_unknown [[--refresh: unknown refresh policy 'never']]
    ${ok2d} --radius 1 --method verlet-list --skin 0.5 --refresh never)
# Periodic domains and the fixed box.
set(per2d neighbours --input ${data}/periodic2d.csv --radius 1)
bad(periodic_without_box [[--periodic needs --box]] ${per2d} --periodic x)
bad(box_odd_count [[--box: '0,10,0' has 3 values; give LO,HI for each axis]]
    ${per2d} --box 0,10,0 --periodic x)
bad(box_one_pair [[--box: '0,10' has 2 values]] ${per2d} --box 0,10)
bad(box_3d_pairs_for_2d [[--box has 3 LO,HI pairs but the input is 2-dimensional]]
    ${per2d} --box 0,10,0,4,0,4)
bad(box_2d_pairs_for_3d [[--box has 2 LO,HI pairs but the input is 3-dimensional]]
    neighbours --input ${data}/small3d.csv --radius 1 --box 0,10,0,4)
bad(box_not_a_number [[--box: 'top' is not a number]] ${per2d} --box 0,10,0,top)
bad(periodic_unknown_axis [[--periodic: 'w' is not an axis]] ${per2d} ${box2d} --periodic x,w)
bad(periodic_axis_twice [[--periodic: axis x is given twice]] ${per2d} ${box2d} --periodic x,x)
bad(periodic_z_in_2d [[--periodic: axis z does not exist in a 2-dimensional input]]
    ${per2d} ${box2d} --periodic z)
bad(point_outside_box [[particle 1 lies outside the domain: coordinate 9\.[56].* on axis 0]]
    ${per2d} --box 0,9,0,4 --periodic x)
bad(point_on_periodic_upper_face [[particle 4 lies outside the domain: .* on axis 1 .*periodic]]
    ${per2d} --box 0,10,0,3.8 --periodic y)
bad(radius_not_below_half_period [[must be below half the periodic length 4 on axis 1]]
    neighbours --input ${data}/periodic2d.csv --radius 2 ${box2d} --periodic y)
# Output paths that cannot be written.
sphns_cli_test(error.output_directory_missing MODE error NO_SENTINEL
               ERROR_REGEX [[--output: .*no/such/dir/pairs\.csv: cannot create a file in its directory: No such file]]
               OUTPUT_PATH ${CMAKE_CURRENT_BINARY_DIR}/work/neighbours.error.output_directory_missing/no/such/dir/pairs.csv
               ARGS ${ok2d} --radius 1)
sphns_cli_test(error.output_is_directory MODE error NO_SENTINEL
               ERROR_REGEX [[--output: .*outdir: is a directory]]
               MAKE_DIRECTORIES outdir
               OUTPUT_PATH ${CMAKE_CURRENT_BINARY_DIR}/work/neighbours.error.output_is_directory/outdir
               ARGS ${ok2d} --radius 1)

# --- the version and the SIMD target: --version, --simd, the "simd" summary key -------------------
# sphns_simd_test(<name> MODE version|compare|run ARGS <arg>... [EXPECT_TARGET <target>]
#                 [CLOUD <dim> <count> <side>])
# adds the CTest test cli.simd.<name>, driven by simd_cli.cmake (see its header).
function(sphns_simd_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "MODE;EXPECT_TARGET" "ARGS;CLOUD")
  add_test(NAME cli.simd.${name}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:sphns_cli>
                   "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work/simd.${name}" "-DMODE=${T_MODE}"
                   "-DARGS=${T_ARGS}" "-DEXPECT_TARGET=${T_EXPECT_TARGET}" "-DCLOUD=${T_CLOUD}"
                   "-DVERSION=${PROJECT_VERSION}" -P ${CMAKE_CURRENT_SOURCE_DIR}/simd_cli.cmake)
  set_tests_properties(cli.simd.${name} PROPERTIES TIMEOUT 60 LABELS cli)
endfunction()

# A tiny dam break of `sphns run` (200 fluid particles, 50 steps) on the SIMD kernels, one thread
# (OpenMP threads spinning on 2 shared cores slow a run down a hundredfold).
set(tiny_run run --set threads=1 --set case.column_width=0.4 --set case.column_height=0.8
             --set case.channel_length=1.6 --set case.wall_height=1.0 --set case.spacing=0.04
             --set time.end=0.005 --set output.interval=0.005 --set output.vtk=false
             --set output.progress=lines --set search.method=sorted-cells)

sphns_simd_test(version MODE version)
sphns_simd_test(version_forced MODE version ARGS --simd FALLBACK EXPECT_TARGET FALLBACK)
sphns_simd_test(run_summary MODE run ARGS ${tiny_run})
sphns_simd_test(run_summary_forced MODE run ARGS --simd FALLBACK ${tiny_run}
                EXPECT_TARGET FALLBACK)
# The library's message lists the targets, the portable one last.
sphns_cli_test(unknown_target MODE error GROUP simd
               ERROR_REGEX [[SIMD target 'NOPE' is not available; this build and CPU offer: ([A-Z0-9_]+, )*(EMU128|SCALAR)]]
               ARGS --simd NOPE ${ok2d} --radius 1)
sphns_cli_test(unknown_target_version MODE error GROUP simd NO_OUTPUT
               ERROR_REGEX [[SIMD target 'NOPE' is not available]] ARGS --simd NOPE --version)
sphns_cli_test(help_names_simd MODE text NO_OUTPUT GROUP simd ARGS --help
               STDOUT_REGEX "--simd TARGET +Run the SIMD kernels \\(search and pair loop\\) on this target.*--version")

# The same pairs, byte for byte, from the portable target and the default one (the summaries
# naming each): the methods on the SIMD kernels (sorted-cells scans cells, the Verlet methods
# filter their lists), both precisions, full and half lists, on the test inputs and on clouds
# of ~16 neighbours per point.
foreach(method sorted-cells sorted-verlet verlet-list cell-verlet)
  method_arguments(${method} method_args)
  set(common neighbours --radius 1 ${method_args})
  sphns_simd_test(${method}.small2d MODE compare EXPECT_TARGET FALLBACK
                  ARGS ${common} --input ${data}/small2d.csv)
  sphns_simd_test(${method}.periodic2d MODE compare EXPECT_TARGET FALLBACK
                  ARGS ${common} --input ${data}/periodic2d.csv ${box2d} --periodic x,y)
  foreach(precision double float)
    foreach(list full half)
      set(args ${common} --precision ${precision})
      if(list STREQUAL "half")
        list(APPEND args --half)
      endif()
      sphns_simd_test(${method}.${precision}.cloud2d_${list} MODE compare
                      EXPECT_TARGET FALLBACK CLOUD 2 600 10 ARGS ${args})
      sphns_simd_test(${method}.${precision}.cloud3d_${list} MODE compare
                      EXPECT_TARGET FALLBACK CLOUD 3 600 5 ARGS ${args})
    endforeach()
  endforeach()
  sphns_simd_test(${method}.cloud3d_periodic MODE compare EXPECT_TARGET FALLBACK
                  CLOUD 3 600 5 ARGS ${common} --box 0,5,0,5,0,5 --periodic x,y,z)
endforeach()

# --- `sphns run`: signals, resume, checkpoints, the surge-front plot, failing writes -----
# Each mode of run_resume.sh (see its header) is one test; a few seconds each in a release
# build, longer under the sanitizers. There signal-TERM stands for the signal modes: signal-INT
# and double-INT take its code paths, and the resumes of kill's history-dependent search run in
# tests/sph/resume_test.cpp (Extension, Resume) under the sanitizers too (60 s of CI saved).
set(run_modes signal-TERM bad extend plot full not-a-directory)
if(NOT SPHNS_TESTS_SANITIZED)
  list(APPEND run_modes signal-INT double-INT kill)
endif()
foreach(mode IN LISTS run_modes)
  add_test(NAME cli.run.${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_resume.sh $<TARGET_FILE:sphns_cli> ${mode}
                   ${CMAKE_CURRENT_BINARY_DIR}/work/run.${mode})
  # COST: started before the short tests (38 s each under the sanitizers).
  set_tests_properties(cli.run.${mode} PROPERTIES TIMEOUT 600 LABELS cli SKIP_RETURN_CODE 77
    COST 50)
endforeach()
