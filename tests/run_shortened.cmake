# Runs PROGRAM on a copy of the shipped case PRM with EXTRA appended (later
# settings override the file's, e.g. a shorter end time and an output folder
# in the build tree) and passes if it exits 0 with output matching REGEX.
get_filename_component(name ${PRM} NAME_WE)
file(READ ${PRM} text)
string(REPLACE "|" "\n" extra "${EXTRA}")
set(copy ${CMAKE_CURRENT_BINARY_DIR}/shortened_${name}.prm)
file(WRITE ${copy} "${text}\n${extra}\nsubsection output\n set directory = output/shortened_${name}\nend\n")
execute_process(COMMAND ${PROGRAM} ${copy} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "exit code ${rc}")
endif()
if(NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'")
endif()
