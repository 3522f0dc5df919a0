# Benchmarks of tangle (Google Benchmark). Speed goals live here, never in timed tests.

# Mechanical model: force evaluation and Hessian assembly on a 2000-staple packing.
find_package(benchmark REQUIRED)
add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE tangle_protocols benchmark::benchmark)
target_compile_options(bench_model PRIVATE ${TANGLE_WARNINGS})

# Explicit path: wall time per sphere-step on the 2000-staple packing.
add_executable(bench_explicit bench_explicit.cpp)
target_link_libraries(bench_explicit PRIVATE tangle_protocols benchmark::benchmark)
target_compile_options(bench_explicit PRIVATE ${TANGLE_WARNINGS})

# Quasi-static path: the pair test run (theta = 90, mu = 0) and the parts of a Newton iteration.
add_executable(bench_quasistatic bench_quasistatic.cpp)
target_link_libraries(bench_quasistatic PRIVATE tangle_protocols benchmark::benchmark)
target_compile_options(bench_quasistatic PRIVATE ${TANGLE_WARNINGS})

# Analysis of one state: entanglement count, staple-force statistics with the Burr fit, chains.
add_executable(bench_analysis bench_analysis.cpp)
target_link_libraries(bench_analysis PRIVATE tangle_protocols benchmark::benchmark)
target_compile_options(bench_analysis PRIVATE ${TANGLE_WARNINGS})

# Random sequential insertion of 2000 staples into the bundle test's box, with its packing fraction.
add_executable(bench_insertion bench_insertion.cpp)
target_link_libraries(bench_insertion PRIVATE tangle_protocols benchmark::benchmark)
target_compile_options(bench_insertion PRIVATE ${TANGLE_WARNINGS})

# Explicit path on the bundle test's pile: cost per sphere-step against the number of staples.
add_executable(bench_bundle bench_bundle.cpp)
target_link_libraries(bench_bundle PRIVATE tangle_protocols benchmark::benchmark)
target_compile_options(bench_bundle PRIVATE ${TANGLE_WARNINGS})
