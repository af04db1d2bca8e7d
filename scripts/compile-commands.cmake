# Prints one line per translation unit of a compile_commands.json:
#   <directory><TAB><source file><TAB><command>
# (cmake -DFILE=build/compile_commands.json -P scripts/compile-commands.cmake), so that
# scripts/compile-times.sh needs no JSON tool besides CMake.
file(READ "${FILE}" json)
string(JSON n LENGTH "${json}")
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON dir GET "${json}" ${i} directory)
  string(JSON src GET "${json}" ${i} file)
  string(JSON cmd GET "${json}" ${i} command)
  message("${dir}\t${src}\t${cmd}")
endforeach()
