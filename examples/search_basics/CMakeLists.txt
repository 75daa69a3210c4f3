# The README's C++ example, built and run by the tests: the README shows this file verbatim
# (example.readme_matches checks it), so the example a newcomer copies is one that compiles.
add_executable(search_basics search_basics.cpp)
target_link_libraries(search_basics PRIVATE sphns::search $<BUILD_INTERFACE:sphns_warnings>)

if(SPHNS_BUILD_TESTS)
  # Three points in a periodic unit square, rc = 0.104: all three pairs, in both rows each.
  add_test(NAME example.search_basics COMMAND search_basics)
  set_tests_properties(example.search_basics PROPERTIES
    PASS_REGULAR_EXPRESSION "0 2\n0 1\n1 2\n1 0\n2 0\n2 1")
  add_test(NAME example.readme_matches
           COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
                   -DEXAMPLE=${CMAKE_CURRENT_SOURCE_DIR}/search_basics.cpp
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_matches.cmake)
endif()
