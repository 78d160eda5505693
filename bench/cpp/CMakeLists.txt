# C++ microbenchmarks of every stage (Google Benchmark, Debian's libbenchmark-dev).
# Built with -DBRICKFIT_BUILD_BENCHMARKS=ON; `make bench-cpp` builds and runs them into JSON.
find_package(benchmark REQUIRED)
add_executable(brickfit_microbench bench_stages.cpp bench_tracker.cpp)
target_link_libraries(brickfit_microbench PRIVATE brickfit::testing benchmark::benchmark_main)
target_compile_options(brickfit_microbench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
