# expect_status(code pattern args...): runs `${SPHNS} ${SUBCOMMAND} args...` and fails unless it
# exits with `code` and its standard error matches `pattern`. Included by the -P scripts that
# check the exit status and message of a subcommand on bad input (SPHNS, SUBCOMMAND set first).
function(expect_status code pattern)
  execute_process(COMMAND ${SPHNS} ${SUBCOMMAND} ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err
                  OUTPUT_VARIABLE out)
  if(NOT rc EQUAL code)
    message(FATAL_ERROR "sphns ${SUBCOMMAND} ${ARGN}: exit ${rc}, expected ${code}\n${err}")
  endif()
  if(NOT err MATCHES "${pattern}")
    message(FATAL_ERROR
            "sphns ${SUBCOMMAND} ${ARGN}: message '${err}' does not match '${pattern}'")
  endif()
endfunction()
