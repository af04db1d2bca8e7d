# libFuzzer targets with AddressSanitizer and UndefinedBehaviorSanitizer (clang only):
# the parameters and mechanism files, CSV tables and both identifiers (docs/verification.md, "Fuzzing").
# scripts/fuzz.sh builds them and runs each from the seeds make_seeds writes.

set(_cablestiff_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                           -fno-omit-frame-pointer -g1)
foreach(target fuzz_parameters_json fuzz_mechanism_json fuzz_csv fuzz_beam_identification fuzz_drive_identification)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE ${_cablestiff_fuzz_flags})
  target_link_options(${target} PRIVATE ${_cablestiff_fuzz_flags})
  target_link_libraries(${target} PRIVATE cablestiff::cablestiff cablestiff_project_options)
endforeach()
target_link_libraries(fuzz_parameters_json PRIVATE cablestiff::json)
target_link_libraries(fuzz_mechanism_json PRIVATE cablestiff::json)

add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE cablestiff::sundials cablestiff::json cablestiff_project_options)
