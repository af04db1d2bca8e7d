# cablestiff_precompiled_core(<out> <compiler> <work dir> <flags...>): precompiles
# <Eigen/Core> with those flags into <work dir>/core.hpp.pch (clang++) or .gch (g++), both
# of which the compiler takes through `-include <work dir>/core.hpp`, and sets <out> to
# those arguments (with -Winvalid-pch, so that g++ says when it cannot use the file instead
# of parsing Core again); to nothing when it does not build, so that callers compile plain.
# Parsing Eigen's Core is most of a -fsyntax-only check of a small file.
function(cablestiff_precompiled_core out compiler work_dir)
  file(MAKE_DIRECTORY ${work_dir})
  set(core ${work_dir}/core.hpp)
  file(WRITE ${core} "#include <Eigen/Core>\n")
  execute_process(COMMAND ${compiler} --version OUTPUT_VARIABLE version ERROR_QUIET)
  set(pch ${core}.gch)
  if(version MATCHES "clang")
    set(pch ${core}.pch)
  endif()
  execute_process(COMMAND ${compiler} ${ARGN} -x c++-header ${core} -o ${pch} RESULT_VARIABLE built
                  OUTPUT_QUIET ERROR_QUIET)
  if(built EQUAL 0)
    set(${out} -Winvalid-pch -include ${core} PARENT_SCOPE)
  else()
    message(STATUS "<Eigen/Core> did not precompile with ${compiler}: compiling without it")
    set(${out} "" PARENT_SCOPE)
  endif()
endfunction()
