# Benchmarks (Google Benchmark, Debian libbenchmark-dev): build/bench/bench_cablestiff.
add_executable(bench_cablestiff bench_cablestiff.cpp bench_mechanism.cpp)
target_link_libraries(bench_cablestiff PRIVATE ${CABLESTIFF_PROGRAM_TARGET} benchmark::benchmark cablestiff_project_options)
target_include_directories(bench_cablestiff PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/allocation_counter.hpp
