# `sphns study --quick` where matplotlib is missing (SPHNS_PYTHON=/bin/false): the study still
# exits 0; there is no PNG and study.md links none, and study.md and stderr say how to make them.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${CMAKE_COMMAND} -E env SPHNS_PYTHON=/bin/false
                        ${SPHNS} study --quick --set output.directory=${OUT}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sphns study --quick without matplotlib: exit ${rc}\n${err}")
endif()
file(GLOB pngs ${OUT}/*.png)
if(pngs)
  message(FATAL_ERROR "PNG files without matplotlib: ${pngs}")
endif()
if(NOT err MATCHES "cannot import matplotlib[^\n]*make it later with: [^\n]*plot_study.py")
  message(FATAL_ERROR "stderr does not say how to make the figures:\n${err}")
endif()
file(READ ${OUT}/study.md md)
if(md MATCHES "\\.png\\)")
  message(FATAL_ERROR "study.md links an image that was not made")
endif()
if(NOT md MATCHES "## Plots\n\nNot made: [^\n]*matplotlib[^\n]*python3 tools/sphns_tools/plot_study.py")
  message(FATAL_ERROR "study.md does not say why there are no figures and how to make them")
endif()
