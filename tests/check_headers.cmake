# Compiles every public header alone, one translation unit each (-fsyntax-only), with one
# compiler and one language standard, warnings as errors: each header includes what it
# uses and builds with that compiler. The headers are seen as a program that links
# cablestiff::compiled sees them (CABLESTIFF_COMPILED); the *-inl.hpp headers, checked
# alone too, hold the definitions that mode leaves out.
#   cmake -DCOMPILER=clang++ -DSTD=20 -DSOURCE_DIR=... -DINCLUDES="a|b" -DIMPLICIT="c|d"
#         -DWORK_DIR=... -P check_headers.cmake
# IMPLICIT: the compilers' own include directories, left out of INCLUDES (an -isystem
# /usr/include would reorder them and break libstdc++'s #include_next).
string(REPLACE "|" ";" includes "${INCLUDES}")
string(REPLACE "|" ";" implicit "${IMPLICIT}")
list(REMOVE_DUPLICATES includes)
list(REMOVE_ITEM includes ${implicit} /usr/include /usr/local/include)
list(FILTER includes EXCLUDE REGEX "^$")  # a dependency without include directories
list(TRANSFORM includes PREPEND "-isystem")
file(GLOB_RECURSE headers RELATIVE ${SOURCE_DIR}/include ${SOURCE_DIR}/include/cablestiff/*.hpp)
list(SORT headers)
file(MAKE_DIRECTORY ${WORK_DIR})
string(TIMESTAMP start "%s")
set(failed "")
foreach(header IN LISTS headers)
  string(MAKE_C_IDENTIFIER ${header} name)
  file(WRITE ${WORK_DIR}/${name}.cpp "#include <${header}>\n")
  execute_process(
    COMMAND ${COMPILER} -std=c++${STD} -fsyntax-only -Wall -Wextra -Wpedantic -Werror
            -DCABLESTIFF_COMPILED -I${SOURCE_DIR}/include ${includes} ${WORK_DIR}/${name}.cpp
    RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(NOT result EQUAL 0)
    list(APPEND failed ${header})
    message("${header} (${COMPILER}, C++${STD}):\n${output}")
  endif()
endforeach()
string(TIMESTAMP end "%s")
math(EXPR seconds "${end} - ${start}")
list(LENGTH headers count)
if(failed)
  list(LENGTH failed nfailed)
  message(FATAL_ERROR "${nfailed} of ${count} headers do not compile alone with ${COMPILER} in C++${STD}: ${failed}")
endif()
message(STATUS "${count} headers compile alone with ${COMPILER} in C++${STD} (${seconds} s)")
