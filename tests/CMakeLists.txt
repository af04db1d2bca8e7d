find_package(GTest REQUIRED)
include(GoogleTest)

# cablestiff_add_test(<name> LABEL <unit|scenario> [SUNDIALS] [JSON])
#   unit:     fast tests, also run under AddressSanitizer + UndefinedBehaviorSanitizer
#   scenario: long closed-loop and frequency-response runs, left out of the sanitizer pass
function(cablestiff_add_test name)
  cmake_parse_arguments(ARG "SUNDIALS;JSON" "LABEL" "" ${ARGN})
  if(CABLESTIFF_SANITIZE AND ARG_LABEL STREQUAL "scenario")
    return()  # the sanitizer pass runs the unit tests only: do not build the others
  endif()
  if(ARG_JSON AND NOT TARGET cablestiff::json)
    message(STATUS "cablestiff: ${name} needs nlohmann_json (Debian: nlohmann-json3-dev): not built")
    return()
  endif()
  add_executable(${name} ${name}.cpp)
  if(ARG_SUNDIALS)
    target_link_libraries(${name} PRIVATE ${CABLESTIFF_PROGRAM_TARGET})
  endif()
  if(ARG_JSON)
    target_link_libraries(${name} PRIVATE cablestiff::json)
  endif()
  target_link_libraries(${name} PRIVATE cablestiff::cablestiff GTest::gtest_main
                                        cablestiff_project_options)
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

cablestiff_add_test(test_jet LABEL unit)
cablestiff_add_test(test_parameters LABEL unit)
cablestiff_add_test(test_io LABEL unit JSON)
cablestiff_add_test(test_cable LABEL unit)
cablestiff_add_test(test_plant LABEL unit)
cablestiff_add_test(test_mechanism LABEL unit SUNDIALS)
cablestiff_add_test(test_mechanism_cascade LABEL unit SUNDIALS)
cablestiff_add_test(test_mechanism_compliance LABEL unit SUNDIALS)
cablestiff_add_test(test_mechanism_controller LABEL unit)
cablestiff_add_test(test_mechanism_file LABEL unit JSON)
cablestiff_add_test(test_mechanism_study LABEL scenario SUNDIALS)
cablestiff_add_test(test_tension_distribution LABEL unit)
cablestiff_add_test(test_workspace LABEL unit)
cablestiff_add_test(test_integrator LABEL unit SUNDIALS)
cablestiff_add_test(test_control LABEL unit)
cablestiff_add_test(test_controller LABEL unit)
cablestiff_add_test(test_trajectory LABEL unit)
cablestiff_add_test(test_closed_loop LABEL unit SUNDIALS)
cablestiff_add_test(test_chatter LABEL unit SUNDIALS)
cablestiff_add_test(test_milling LABEL unit)
cablestiff_add_test(test_regenerative_cutting LABEL unit SUNDIALS)
# Replaces glibc's malloc family: not under the sanitizers, which replace it too.
if(NOT CABLESTIFF_SANITIZE)
  cablestiff_add_test(test_allocation LABEL unit)
endif()
cablestiff_add_test(test_scenarios LABEL scenario SUNDIALS)
cablestiff_add_test(test_frf LABEL unit SUNDIALS)
cablestiff_add_test(test_stiffness LABEL unit SUNDIALS)
cablestiff_add_test(test_design_study LABEL unit SUNDIALS)
# The design study over MPI ranks: 2 ranks under mpiexec (Open MPI, by its environment
# variables: as root, more ranks than cores, and a rank's threads not bound to one core;
# other MPIs ignore them).
if(TARGET cablestiff::mpi)
  set(mpi_environment OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
                      OMPI_MCA_hwloc_base_binding_policy=none)
  add_executable(test_design_study_mpi test_design_study_mpi.cpp)
  target_link_libraries(test_design_study_mpi PRIVATE ${CABLESTIFF_PROGRAM_TARGET} cablestiff::mpi GTest::gtest
                                                      cablestiff_project_options)
  add_test(NAME design_study_mpi_2_ranks
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_design_study_mpi>
            ${MPIEXEC_POSTFLAGS})
  set_tests_properties(design_study_mpi_2_ranks PROPERTIES LABELS mpi PROCESSORS 2 TIMEOUT 300
                                                           ENVIRONMENT "${mpi_environment}")
endif()
cablestiff_add_test(test_identification LABEL unit SUNDIALS)
cablestiff_add_test(test_identification_mismatch LABEL scenario SUNDIALS)
cablestiff_add_test(test_frequency_scenarios LABEL scenario SUNDIALS)

# The installed package and add_subdirectory both serve a consumer project.
if(CABLESTIFF_INSTALL AND NOT CABLESTIFF_SANITIZE)
  # The installed package also serves cablestiff::compiled (built once here); through
  # add_subdirectory the consumer stays header-only (the library would be built again).
  foreach(mode installed subdirectory)
    set(compiled OFF)
    if(mode STREQUAL "installed")
      set(compiled ${CABLESTIFF_COMPILED})
    endif()
    add_test(NAME consumer_${mode}
      COMMAND ${CMAKE_COMMAND}
        -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-${mode} -DMODE=${mode}
        -DCONFIG=$<CONFIG> -DCOMPILED=${compiled} -DMPI=$<TARGET_EXISTS:cablestiff::mpi>
        -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  endforeach()
  set_tests_properties(consumer_installed consumer_subdirectory
    PROPERTIES LABELS package TIMEOUT 600)
endif()

# A user's translation unit of the build-cost budget (docs/performance.md, "Build cost";
# scripts/compile-times.sh times it): it must build and run.
if(CABLESTIFF_WITH_SUNDIALS)
  add_executable(build_cost_user_simulation build_cost/user_simulation.cpp)
  target_link_libraries(build_cost_user_simulation PRIVATE ${CABLESTIFF_PROGRAM_TARGET} cablestiff_project_options)
  add_test(NAME build_cost_user_simulation COMMAND build_cost_user_simulation)
  set_tests_properties(build_cost_user_simulation PROPERTIES LABELS unit)
endif()

find_program(CABLESTIFF_CLANGXX NAMES clang++ clang++-14)
if(NOT CABLESTIFF_CLANGXX)
  message(STATUS "cablestiff: clang++ not found (Debian: clang): headers checked with ${CMAKE_CXX_COMPILER_ID} only")
endif()

# Compilations with Eigen's include path alone (not under the sanitizers):
# - linearisation, compliance and margins: no SUNDIALS header reached, no library linked
#   (tests/check_without_sundials.cmake; by clang++ when installed: at -O0 it compiles
#   this file in a third of g++'s time and memory);
# - an observer or a controller that does not model its concept fails with the library's
#   message (tests/check_concept_messages.cmake).
if(NOT CABLESTIFF_SANITIZE)
  set(eigen_includes "$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,|>")
  set(without_sundials_compiler ${CMAKE_CXX_COMPILER})
  if(CABLESTIFF_CLANGXX)
    set(without_sundials_compiler ${CABLESTIFF_CLANGXX})
  endif()
  add_test(NAME analysis_without_sundials
    COMMAND ${CMAKE_COMMAND} -DCOMPILER=${without_sundials_compiler} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            "-DEIGEN_INCLUDES=${eigen_includes}" -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/without-sundials
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_without_sundials.cmake)
  set_tests_properties(analysis_without_sundials PROPERTIES LABELS package TIMEOUT 600 COST 60)
  add_test(NAME observer_concept_messages
    COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            "-DINCLUDES=${eigen_includes}" -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/concept-messages
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_concept_messages.cmake)
  set_tests_properties(observer_concept_messages PROPERTIES LABELS unit TIMEOUT 300 COST 20)
endif()

# Every public header alone in C++20 with clang++ (when installed: its -fsyntax-only takes
# 70 % of g++'s time), and all of them together in C++20 with g++; with one compiler only,
# that one checks them alone in C++20 and C++17. scripts/test.sh builds the tree in C++17
# with g++ and its sanitizer tree with clang++, so that each compiler sees the headers in
# each standard (docs/verification.md, "Every public header alone").
if(NOT CABLESTIFF_SANITIZE AND CABLESTIFF_WITH_SUNDIALS AND TARGET cablestiff_json)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    find_program(CABLESTIFF_GXX NAMES g++)
    set(clang_compiler ${CMAKE_CXX_COMPILER})
    set(gnu_compiler ${CABLESTIFF_GXX})
    if(NOT CABLESTIFF_GXX)
      message(STATUS "cablestiff: g++ not found: headers checked with clang++ only")
    endif()
  else()
    set(clang_compiler ${CABLESTIFF_CLANGXX})
    set(gnu_compiler ${CMAKE_CXX_COMPILER})
  endif()
  list(GET _cablestiff_sundials 0 sundials_target)
  set(header_includes "${PROJECT_BINARY_DIR}/include")
  set(header_dependencies Eigen3::Eigen nlohmann_json::nlohmann_json ${sundials_target})
  set(header_excluded "")
  if(TARGET cablestiff::mpi)
    list(APPEND header_dependencies MPI::MPI_CXX)
  else()
    set(header_excluded cablestiff/analysis/design_study_mpi.hpp)  # needs <mpi.h>
  endif()
  foreach(dependency ${header_dependencies})
    string(APPEND header_includes "|$<JOIN:$<TARGET_PROPERTY:${dependency},INTERFACE_INCLUDE_DIRECTORIES>,|>")
  endforeach()
  string(REPLACE ";" "|" header_implicit "${CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES}")
  # The headers alone take about 160 s of one core with clang++: in two tests, one per core.
  function(cablestiff_add_header_check how name compiler std)
    set(together OFF)
    set(shards 2)
    if(how STREQUAL "together")
      set(together ON)
      set(shards 1)
    endif()
    math(EXPR last "${shards} - 1")
    foreach(shard RANGE ${last})
      set(test headers_${how}_${name}_cxx${std})
      if(shards GREATER 1)
        math(EXPR part "${shard} + 1")
        string(APPEND test "_${part}of${shards}")
      endif()
      add_test(NAME ${test}
        COMMAND ${CMAKE_COMMAND} -DCOMPILER=${compiler} -DSTD=${std} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                "-DINCLUDES=${header_includes}" "-DIMPLICIT=${header_implicit}" "-DEXCLUDE=${header_excluded}"
                -DTOGETHER=${together}
                -DSHARD=${shard} -DSHARDS=${shards} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${test}
                -P ${CMAKE_CURRENT_SOURCE_DIR}/check_headers.cmake)
      set_tests_properties(${test} PROPERTIES LABELS headers TIMEOUT 900 COST 200)
    endforeach()
  endfunction()
  if(clang_compiler AND gnu_compiler)
    cablestiff_add_header_check(alone clangxx ${clang_compiler} 20)
    cablestiff_add_header_check(together gxx ${gnu_compiler} 20)
  else()
    set(own_name gxx)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      set(own_name clangxx)
    endif()
    cablestiff_add_header_check(alone ${own_name} ${CMAKE_CXX_COMPILER} 20)
    cablestiff_add_header_check(alone ${own_name} ${CMAKE_CXX_COMPILER} 17)
  endif()
endif()

# The README's code example is tests/consumer/main.cpp verbatim, so it is compiled and run.
add_test(NAME readme_example_is_compiled
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
          -DSNIPPET=${CMAKE_CURRENT_SOURCE_DIR}/consumer/main.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_snippet.cmake)
set_tests_properties(readme_example_is_compiled PROPERTIES LABELS unit)

# The frequency-response example on a shortened chirp writes its tables and figures.
if(TARGET frequency_response)
  set(variants beam_alone prestressed position_continuous position_sampled torque_continuous torque_sampled)
  list(TRANSFORM variants PREPEND "frf_" OUTPUT_VARIABLE csv)
  list(TRANSFORM csv APPEND ".csv")
  add_test(NAME example_frequency_response
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:frequency_response>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-frequency-response "-DARGS=--sweep;10;--rest;5"
            "-DFILES=${csv};frf_beam_alone_stepped.csv;frf_position_sampled_tension_only.csv;frf_torque_sampled_tension_only.csv"
            "-DFIGURES=fig9_bode.png;fig11_bode.png;deliverable_bode.png"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_frequency_response PROPERTIES LABELS scenario TIMEOUT 600)
endif()

# identify on the library's own records writes the parameters file; an example loads it.
if(TARGET identify AND TARGET free_vibration)
  set(identify_out ${CMAKE_CURRENT_BINARY_DIR}/example-identify)
  add_test(NAME example_identify
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:identify> -DOUT=${identify_out}
            "-DFILES=identified.json;record_beam_release.csv;record_sweep_drive1.csv;identify_verification_drive1.csv;identify_verification_drive2.csv"
            "-DFIGURES=identify_verification.png" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  add_test(NAME example_params_from_identify
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:free_vibration> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-params
            "-DARGS=--params;${identify_out}/identified.json" "-DFILES=free_vibration.csv"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  # With a static record (tests/data/beam_static.csv: 0 to 49.05 N in 4.905 N steps on a
  # 4604.75 N/m beam, 0.15 mm gauge zero, 1 um gauge noise, synthetic): k, its interval and
  # the parameters written with it (4604.63 N/m, not the 4604.75 of E, J, L).
  add_test(NAME example_identify_static
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:identify> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-identify-static
            "-DARGS=--static;${CMAKE_CURRENT_SOURCE_DIR}/data/beam_static.csv" "-DFILES=identified.json"
            -DCONTAINS_FILE=identified.json "-DCONTAINS=\"k\": 4604\\.6[0-9]+,.*\"k_source\": \"static record\", \"k_ci95\": \\[460[0-9]\\.[0-9]+, 460[0-9]\\.[0-9]+\\]"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_identify_static PROPERTIES LABELS scenario TIMEOUT 600)
  set_tests_properties(example_identify PROPERTIES LABELS scenario TIMEOUT 600 FIXTURES_SETUP identified)
  set_tests_properties(example_params_from_identify PROPERTIES LABELS scenario TIMEOUT 600 FIXTURES_REQUIRED identified)
endif()

# The stiffness example on a shortened force chirp writes its tables and figure.
if(TARGET stiffness)
  add_test(NAME example_stiffness
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:stiffness> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-stiffness
            "-DARGS=--sweep;20" "-DFILES=compliance_linear.csv;compliance_simulated.csv;stiffness.csv;disturbance_rejection.csv;chatter.csv;chatter_lobes_beam_alone.csv;chatter_lobes_prestressed.csv;chatter_lobes_position.csv;chatter_lobes_torque.csv;chatter_lobes_torque_sampled.csv;chatter_lobes_position_sampled.csv"
            "-DFIGURES=compliance.png;chatter_lobes.png" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_stiffness PROPERTIES LABELS scenario TIMEOUT 600)
endif()

# A bad number on an example's command line is refused with its value: a count that is
# not a whole number, and a text where a number belongs.
if(TARGET design_study AND TARGET stiffness)
  add_test(NAME example_rejects_a_fractional_count
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:design_study> "-DARGS=--samples;2.5"
            "-DEXPECT=not a whole number from 0 to 2147483647: 2.5" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_argument.cmake)
  add_test(NAME example_rejects_a_text_for_a_number
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:stiffness> "-DARGS=--force;ten"
            "-DEXPECT=not a finite number: ten" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_argument.cmake)
  set_tests_properties(example_rejects_a_fractional_count example_rejects_a_text_for_a_number PROPERTIES LABELS unit)
endif()

# The design study example on a small Monte Carlo sample writes its tables and figures.
if(TARGET design_study)
  add_test(NAME example_design_study
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:design_study> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-design-study
            "-DARGS=--samples;20" "-DFILES=design_sweep.csv;monte_carlo.csv"
            "-DFIGURES=design_study.png;monte_carlo.png" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_design_study PROPERTIES LABELS scenario TIMEOUT 600)
endif()

# The design study example writes the same tables bit for bit on threads and on MPI ranks.
if(TARGET design_study_mpi)
  add_test(NAME example_design_study_mpi
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:design_study> -DEXE_MPI=$<TARGET_FILE:design_study_mpi>
            "-DMPIEXEC=${MPIEXEC_EXECUTABLE};${MPIEXEC_NUMPROC_FLAG}" "-DPREFLAGS=${MPIEXEC_PREFLAGS}"
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/example-design-study-mpi "-DARGS=--samples;20"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi_design_study.cmake)
  set_tests_properties(example_design_study_mpi PROPERTIES LABELS mpi PROCESSORS 2 TIMEOUT 600
                                                           ENVIRONMENT "${mpi_environment}")
endif()

# A controller and observer of one's own on the sampled loop: the example exits non-zero
# when its tracking error or its compliance departs from its own linearised prediction,
# or the cascade's simulated compliance does not approach the continuous linearisation
# with the sample period.
if(TARGET custom_controller)
  add_test(NAME example_custom_controller
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:custom_controller> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-custom-controller
            "-DFILES=custom_controller.csv;custom_controller_compliance.csv;custom_controller_compliance_curves.csv" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_custom_controller PROPERTIES LABELS scenario TIMEOUT 300)
endif()

# The mechanism presets side by side (the cantilever under both cascades) write their
# tables and figures.
if(TARGET mechanisms)
  add_test(NAME example_mechanisms
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:mechanisms> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-mechanisms
            "-DFILES=mechanisms_frf.csv;mechanisms_summary.csv;mechanisms_tracking_stand.csv;mechanisms_tracking_cantilever3.csv;mechanisms_tracking_cantilever3_modal.csv;mechanisms_tracking_quill4.csv;mechanisms_tracking_quill4_circle.csv;workspace_stand.csv;workspace_quill4.csv;milling_lobes_quill4.csv;mechanisms_sampled_frf.csv"
            "-DFIGURES=mechanisms_frf.png;mechanisms_sampled_frf.png;mechanisms_tracking.png;workspace.png" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_mechanisms PROPERTIES LABELS scenario TIMEOUT 300)
  # One's own mechanism from its file: a third cable, tension-only, from above.
  add_test(NAME example_mechanisms_from_a_file
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:mechanisms> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-mechanisms-file
            "-DARGS=--mechanism;${CMAKE_CURRENT_SOURCE_DIR}/data/mechanism_three_cables.json"
            "-DFILES=mechanisms_sampled_file.csv;mechanism_stand.json;mechanism_quill4.json"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_mechanisms_from_a_file PROPERTIES LABELS scenario TIMEOUT 300)
endif()

# The controller in real time at 1 kHz for 5 s prints and writes its timing table (no
# timing is asserted: the machine is shared).
if(TARGET stand_loop)
  add_test(NAME example_stand_loop
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:stand_loop> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example-stand-loop
            "-DARGS=--duration;5" "-DFILES=stand_loop.csv" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_stand_loop PROPERTIES LABELS scenario TIMEOUT 120 RUN_SERIAL TRUE)
endif()

# The README's main job on a shortened chirp: summary.json against the paper's values.
if(TARGET reproduce)
  add_test(NAME reproduce_summary
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:reproduce> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/reproduce
            "-DARGS=--quick;1" -DBEFORE=${CMAKE_CURRENT_SOURCE_DIR}/data/summary_paper_stand.json
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.cmake)
  set_tests_properties(reproduce_summary PROPERTIES LABELS scenario TIMEOUT 900)
endif()
