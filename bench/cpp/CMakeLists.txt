# C++ microbenchmarks of every stage (Google Benchmark, Debian's libbenchmark-dev).
# Built with -DBRICKFIT_BUILD_BENCHMARKS=ON; `make bench-cpp` builds and runs them into JSON.
find_package(benchmark REQUIRED)
add_executable(brickfit_microbench bench_stages.cpp bench_tracker.cpp)
target_link_libraries(brickfit_microbench PRIVATE brickfit::testing benchmark::benchmark_main)
target_compile_options(brickfit_microbench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

# A peer benchmark against ViSP's model-based tracker (vpMbGenericTracker), a plain executable
# that prints a table and writes bench/results/visp_peer.json. OFF by default: nothing else
# needs ViSP. Debian: apt-get install libvisp-dev (3.5).
option(BRICKFIT_BUILD_VISP_PEER "Build the ViSP model-based tracker peer (needs libvisp-dev)" OFF)
if(BRICKFIT_BUILD_VISP_PEER)
  # In a function: VISPConfig.cmake sets CMAKE_CXX_FLAGS (-fopenmp, -fPIC) and CMAKE_CXX_STANDARD,
  # which would otherwise leak into this directory's other targets.
  function(brickfit_add_visp_peer)
    find_package(VISP REQUIRED COMPONENTS core mbt)  # visp_core, visp_mbt (visp_me etc. come with mbt)
    message(STATUS "ViSP ${VISP_VERSION_STRING} for brickfit_visp_peer: ${VISP_LIBRARIES}")
    add_executable(brickfit_visp_peer visp_peer.cpp)
    target_include_directories(brickfit_visp_peer SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
    target_link_libraries(brickfit_visp_peer PRIVATE brickfit::testing ${VISP_LIBRARIES})
    target_compile_definitions(brickfit_visp_peer PRIVATE BRICKFIT_VERSION="${PROJECT_VERSION}")
    target_compile_options(brickfit_visp_peer PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  endfunction()
  brickfit_add_visp_peer()
endif()
