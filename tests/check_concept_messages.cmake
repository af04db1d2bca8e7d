# A type that does not model the observer, controller, recorder, continuous-law or
# trajectory concept fails to compile with the library's one-line message: compiles
# tests/concepts/bad_parts.cpp once per case and expects the compilation to fail with that
# message among the compiler's errors (<Eigen/Core> precompiled in front: the file's
# parts do not depend on where Core comes in).
#   cmake -DCOMPILER=g++ -DSOURCE_DIR=... -DINCLUDES="a|b" -DWORK_DIR=... -P check_concept_messages.cmake
string(REPLACE "|" ";" includes "${INCLUDES}")
list(REMOVE_ITEM includes /usr/include /usr/local/include)
list(TRANSFORM includes PREPEND "-isystem")
set(cases
  "NO_TYPES|an observer needs the types State, Measurement, ModelState"
  "NO_STEP|a sampled observer needs step(q, IntervalInputs<Mode>, h)"
  "WRONG_MODE|the observer's NQ must be the drive mode's measured coordinates"
  "COMMAND_BY_VALUE|a sampled controller needs initialise(t0, q0, trajectory) and step(t, q, trajectory)"
  "RECORDER_WRONG_ARGUMENT|a recorder is called as recorder(record) with a const LoopRecord&"
  "LAW_FOR_DOUBLE_ONLY|a continuous law's rate must be a template on the scalar S"
  "NOT_A_TRAJECTORY|a trajectory needs evaluate(t, side) returning Reference"
  "NEITHER_CONTROLLER_NOR_LAW|simulate takes the cascade's options, a sampled controller"
  "MECHANISM_OBSERVER_WITHOUT_RATE|a mechanism loop's observer needs model(), size(), measurementSize()"
  "MECHANISM_OBSERVER_WITHOUT_CAST|linearizeMechanismLoop differentiates the loop on jets: its observer needs cast<J>()"
  "MECHANISM_SAMPLED_OBSERVER_WITHOUT_PREDICT|a mechanism controller's observer needs model(), samplePeriod()"
  "MECHANISM_LOOP_WITHOUT_OBSERVER_HEADER|a mechanism loop with an observer needs the observer's definition")
if(NOT WORK_DIR)
  message(FATAL_ERROR "check_concept_messages.cmake needs -DWORK_DIR=<folder for the precompiled header>")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/precompiled_core.cmake)
set(flags -std=c++17 -I${SOURCE_DIR}/include ${includes})
cablestiff_precompiled_core(core ${COMPILER} ${WORK_DIR} ${flags})
foreach(case IN LISTS cases)
  string(REPLACE "|" ";" case "${case}")
  list(GET case 0 macro)
  list(GET case 1 expected)
  execute_process(
    COMMAND ${COMPILER} ${flags} -fsyntax-only -D${macro} ${core} ${SOURCE_DIR}/tests/concepts/bad_parts.cpp
    RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(result EQUAL 0)
    message(FATAL_ERROR "${macro}: an observer that does not model the concept compiled")
  endif()
  string(FIND "${output}" "error: static assertion failed: cablestiff: ${expected}" at)
  if(at EQUAL -1)
    string(FIND "${output}" "error: static_assert failed due to requirement" clang_at)
    string(FIND "${output}" "cablestiff: ${expected}" text_at)
    if(clang_at EQUAL -1 OR text_at EQUAL -1)
      message(FATAL_ERROR "${macro}: expected the message \"cablestiff: ${expected}\", got:\n${output}")
    endif()
  endif()
  message(STATUS "${macro}: cablestiff: ${expected}")
endforeach()
