# Runs PROGRAM on PRM and passes if it exits non-zero with output matching REGEX.
execute_process(COMMAND ${PROGRAM} ${PRM} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit code, got 0")
endif()
if(NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'")
endif()
if("${out}${err}" MATCHES "Segmentation|terminate called|Aborted")
  message(FATAL_ERROR "the program crashed instead of stopping cleanly")
endif()
