# Fails unless the file SNIPPET appears verbatim in README.
file(READ ${README} readme)
file(READ ${SNIPPET} snippet)
string(FIND "${readme}" "${snippet}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "README.md does not contain ${SNIPPET} verbatim: update the README's example")
endif()
