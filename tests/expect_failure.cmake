# Runs PROGRAM on PRM and passes if it exits non-zero with output matching
# REGEX; with EXIT_CODE, with that exit code; with FILE, if that file exists
# afterwards.
execute_process(COMMAND ${PROGRAM} ${PRM} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit code, got 0")
endif()
if(DEFINED EXIT_CODE AND NOT rc EQUAL EXIT_CODE)
  message(FATAL_ERROR "expected exit code ${EXIT_CODE}, got ${rc}")
endif()
if(NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'")
endif()
if("${out}${err}" MATCHES "Segmentation|terminate called|Aborted")
  message(FATAL_ERROR "the program crashed instead of stopping cleanly")
endif()
if(DEFINED FILE AND NOT EXISTS "${FILE}")
  message(FATAL_ERROR "'${FILE}' was not written")
endif()
