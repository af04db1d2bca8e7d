# Runs an example with a bad command line and checks that it refuses it: exit code 2 and
# a message that names the value.
#   -DEXE=<program> -DARGS="<args;...>" -DEXPECT=<regex>
execute_process(COMMAND "${EXE}" ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "${EXE} ${ARGS}: exit code ${rc}, expected 2\n${out}${err}")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT}")
  message(FATAL_ERROR "${EXE} ${ARGS}: the message does not match '${EXPECT}':\n${out}${err}")
endif()
