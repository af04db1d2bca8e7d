# Compiles every public header alone, one translation unit each (-fsyntax-only), with one
# compiler and one language standard, warnings as errors: each header includes what it
# uses and builds with that compiler. With -DTOGETHER=ON, all headers in one translation
# unit instead: every header builds with that compiler and standard (what it includes is
# the same with every compiler on one standard library, so one compiler checks that alone).
# The headers are seen as a program that links cablestiff::compiled sees them
# (CABLESTIFF_COMPILED); the *-inl.hpp headers, checked too, hold the definitions that
# mode leaves out.
# With -DSHARD=i -DSHARDS=n, only every n-th header from the i-th (0-based), so that n tests
# share the work between cores.
#   cmake -DCOMPILER=clang++ -DSTD=20 -DSOURCE_DIR=... -DINCLUDES="a|b" -DIMPLICIT="c|d"
#         -DWORK_DIR=... [-DTOGETHER=ON] [-DSHARD=0 -DSHARDS=2] -P check_headers.cmake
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
if(SHARDS)
  set(shard "")
  list(LENGTH headers all)
  foreach(i RANGE ${SHARD} ${all} ${SHARDS})
    if(i LESS all)
      list(GET headers ${i} header)
      list(APPEND shard ${header})
    endif()
  endforeach()
  set(headers ${shard})
endif()
file(MAKE_DIRECTORY ${WORK_DIR})
string(TIMESTAMP start "%s")
set(failed "")
function(check_unit name text what)  # compiles one translation unit; appends `what` to failed
  file(WRITE ${WORK_DIR}/${name}.cpp "${text}")
  execute_process(
    COMMAND ${COMPILER} -std=c++${STD} -fsyntax-only -Wall -Wextra -Wpedantic -Werror
            -DCABLESTIFF_COMPILED -I${SOURCE_DIR}/include ${includes} ${WORK_DIR}/${name}.cpp
    RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(NOT result EQUAL 0)
    set(failed ${failed} ${what} PARENT_SCOPE)
    message("${what} (${COMPILER}, C++${STD}):\n${output}")
  endif()
endfunction()
if(TOGETHER)
  list(TRANSFORM headers REPLACE "(.+)" "#include <\\1>\n" OUTPUT_VARIABLE lines)
  string(JOIN "" text ${lines})
  check_unit(all_headers "${text}" "all headers together")
else()
  foreach(header IN LISTS headers)
    string(MAKE_C_IDENTIFIER ${header} name)
    check_unit(${name} "#include <${header}>\n" ${header})
  endforeach()
endif()
string(TIMESTAMP end "%s")
math(EXPR seconds "${end} - ${start}")
list(LENGTH headers count)
set(how alone)
if(TOGETHER)
  set(how together)
endif()
if(failed)
  message(FATAL_ERROR "not every header compiles ${how} with ${COMPILER} in C++${STD}: ${failed}")
endif()
message(STATUS "${count} headers compile ${how} with ${COMPILER} in C++${STD} (${seconds} s)")
