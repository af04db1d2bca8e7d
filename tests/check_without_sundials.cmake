# The algebraic analysis needs only Eigen: compiles tests/without_sundials/main.cpp with the
# include paths of cablestiff and Eigen alone, checks from the compiler's dependency list
# that no SUNDIALS (or other optional) header was reached (Debian installs SUNDIALS in
# /usr/include, so an include path alone would not show it), links no library and runs it.
#   cmake -DCOMPILER=g++ -DSOURCE_DIR=... -DEIGEN_INCLUDES="a|b" -DWORK_DIR=... -P check_without_sundials.cmake
string(REPLACE "|" ";" eigen "${EIGEN_INCLUDES}")
list(REMOVE_ITEM eigen /usr/include /usr/local/include)
list(TRANSFORM eigen PREPEND "-isystem")
set(source ${SOURCE_DIR}/tests/without_sundials/main.cpp)
set(flags -std=c++17 -Wall -Wextra -Werror -I${SOURCE_DIR}/include ${eigen})
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(COMMAND ${COMPILER} ${flags} -M ${source}
                RESULT_VARIABLE result OUTPUT_VARIABLE deps ERROR_VARIABLE error)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the dependency scan failed:\n${error}")
endif()
string(REGEX MATCHALL "[^ \\\n]*/(sundials|cvode|arkode|nvector|sunlinsol|sunmatrix|sunnonlinsol|nlohmann)/[^ \\\n]*" reached "${deps}")
if(reached)
  list(REMOVE_DUPLICATES reached)
  message(FATAL_ERROR "the algebraic analysis reaches headers beyond Eigen: ${reached}")
endif()
execute_process(COMMAND ${COMPILER} ${flags} ${source} -o ${WORK_DIR}/without_sundials
                RESULT_VARIABLE result ERROR_VARIABLE error)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "compiling and linking with Eigen alone failed:\n${error}")
endif()
execute_process(COMMAND ${WORK_DIR}/without_sundials RESULT_VARIABLE result OUTPUT_VARIABLE output)
message("${output}")
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the analysis built with Eigen alone gave wrong figures (exit ${result})")
endif()
