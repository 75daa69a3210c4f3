# Output files: atomic replacement, line appending, failing writes naming the file,
# and the number formatters.
add_executable(io_tests atomic_file_test.cpp text_test.cpp)
target_link_libraries(io_tests PRIVATE sphns::sphns sphns_warnings GTest::gtest_main)
sphns_gtests(io_tests TIMEOUT 120)
