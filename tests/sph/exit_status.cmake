# Runs `sphns run` with bad input and checks the exit status is 2 and the message names the key.
set(SUBCOMMAND run)
include(${CMAKE_CURRENT_LIST_DIR}/../cmake/expect_status.cmake)
expect_status(2 "sph.xsph: must be in" --set sph.xsph=2)
expect_status(2 "unknown section" --set foo.bar=1)
expect_status(2 "expected section.key=value" --set time.step)
expect_status(2 "time.variable: expected true or false" --set time.variable=3)
expect_status(2 "case.column_width" --set case.column_width=30)
