# Runs PROGRAM with the arguments ARGS ('|'-separated) and passes if its exit
# code is 0 (or non-zero with EXPECT_FAILURE) and its output matches REGEX;
# with FILE and FILE_REGEX, the file FILE must also match FILE_REGEX.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${PROGRAM} ${args} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(EXPECT_FAILURE)
  if(rc EQUAL 0)
    message(FATAL_ERROR "exit code 0, expected a failure")
  endif()
elseif(NOT rc EQUAL 0)
  message(FATAL_ERROR "exit code ${rc}")
endif()
if(NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'")
endif()
if(FILE)
  file(READ ${FILE} text)
  if(NOT "${text}" MATCHES "${FILE_REGEX}")
    message(FATAL_ERROR "${FILE} does not match '${FILE_REGEX}'")
  endif()
endif()
