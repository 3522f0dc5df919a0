# Benchmarks of tangle (google benchmark). None are defined yet.

# Mechanical model: force evaluation and Hessian assembly on a 2000-staple packing.
find_package(benchmark REQUIRED)
add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE tangle_models benchmark::benchmark)
target_compile_options(bench_model PRIVATE ${TANGLE_WARNINGS})
