# The sensitivity study: configuration grid, options, CSV writer, helpers, and a quick
# end-to-end study (outputs complete and consistent; no timing is asserted); its resume files
#: journal, window states, interruption and resume through the library.
add_executable(study_tests
  grid_test.cpp
  journal_test.cpp
  observer_test.cpp
  quick_study_test.cpp
  study_config_test.cpp
  resume_test.cpp
)
target_link_libraries(study_tests PRIVATE sphns::study sphns_warnings GTest::gtest_main)
# The key-table test reads docs/cli.md.
target_compile_definitions(study_tests PRIVATE SPHNS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sphns_gtests(study_tests SHARDS 2 TIMEOUT 1200)

if(TARGET sphns_cli)
  set(_study $<TARGET_FILE:sphns_cli> study)
  # `sphns study --quick` into a fresh directory: exit 0, study.csv complete, study.md written.
  add_test(NAME study.cli.quick COMMAND ${CMAKE_COMMAND} -DSPHNS=$<TARGET_FILE:sphns_cli>
           -DOUT=${CMAKE_CURRENT_BINARY_DIR}/quick -P ${CMAKE_CURRENT_SOURCE_DIR}/check_quick.cmake)
  set_tests_properties(study.cli.quick PROPERTIES TIMEOUT 600 FIXTURES_SETUP study_quick)
  # The plots from that CSV (skipped where matplotlib is missing: exit 77).
  find_program(SPHNS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(SPHNS_PYTHON3)
    add_test(NAME study.plots COMMAND ${SPHNS_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/sphns_tools/plot_study.py
             ${CMAKE_CURRENT_BINARY_DIR}/quick)
    set_tests_properties(study.plots PROPERTIES FIXTURES_REQUIRED study_quick SKIP_RETURN_CODE 77)
  endif()
  # One configuration file for both commands: the study prints its [study] keys as read, and
  # sphns run reads the same file (checking [study] and ignoring it).
  set(_both ${CMAKE_CURRENT_SOURCE_DIR}/data/study_and_run.toml)
  add_test(NAME study.cli.print_config COMMAND ${_study} ${_both} --print-config
           --set study.repeats=4)
  set_tests_properties(study.cli.print_config PROPERTIES PASS_REGULAR_EXPRESSION
    "spacing = 0.2\n.*\\[study\\]\nwindows = \\[0.0, 0.25\\]\n.*repeats = 4\n.*cell_sizes = \\[\"none\", \"rc\", 0.8\\]")
  add_test(NAME study.cli.run_reads_study_file COMMAND $<TARGET_FILE:sphns_cli> run ${_both}
           --print-config)
  set_tests_properties(study.cli.run_reads_study_file PROPERTIES PASS_REGULAR_EXPRESSION
    "spacing = 0.2\n" FAIL_REGULAR_EXPRESSION "\\[study\\]")
  # Interrupted by real signals (SIGINT, then SIGTERM) and resumed to the end; then what
  # --resume refuses (exit 2). Figures are not made there (SPHNS_PYTHON=/bin/false).
  find_program(SPHNS_BASH NAMES bash)
  if(SPHNS_BASH)
    add_test(NAME study.cli.resume
             COMMAND ${SPHNS_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh $<TARGET_FILE:sphns_cli>
                     ${CMAKE_CURRENT_BINARY_DIR}/resume ${CMAKE_CURRENT_BINARY_DIR}/quick/study.csv)
    set_tests_properties(study.cli.resume PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED study_quick
                         FIXTURES_SETUP study_interrupted)
    add_test(NAME study.cli.resume_refusals
             COMMAND ${SPHNS_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/resume_refusals.sh
                     $<TARGET_FILE:sphns_cli> ${CMAKE_CURRENT_BINARY_DIR}/resume)
    set_tests_properties(study.cli.resume_refusals PROPERTIES FIXTURES_REQUIRED study_interrupted)
  endif()
  # Without matplotlib (SPHNS_PYTHON=/bin/false): exit 0, no PNG, no image link, and study.md
  # and stderr say how to make the figures.
  add_test(NAME study.cli.no_figures COMMAND ${CMAKE_COMMAND} -DSPHNS=$<TARGET_FILE:sphns_cli>
           -DOUT=${CMAKE_CURRENT_BINARY_DIR}/no_figures
           -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_figures.cmake)
  # Bad input: exit status 2 and a message naming the key.
  add_test(NAME study.cli.exit_status COMMAND ${CMAKE_COMMAND} -DSPHNS=$<TARGET_FILE:sphns_cli>
           -P ${CMAKE_CURRENT_SOURCE_DIR}/exit_status.cmake)
endif()
