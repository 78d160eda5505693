# brickfit: top-level build. The C++ core (cpp/) builds on its own; this file adds the
# Python module (when built by scikit-build-core or BRICKFIT_BUILD_PYTHON=ON), the GoogleTest
# tests and the Google Benchmark microbenchmarks, each behind its own option.
cmake_minimum_required(VERSION 3.18...3.31)

include(cpp/cmake/brickfit_version.cmake)
project(brickfit VERSION ${BRICKFIT_VERSION} LANGUAGES C CXX)

if(DEFINED SKBUILD)
  set(_bf_python_default ON)
else()
  set(_bf_python_default OFF)
endif()
option(BRICKFIT_BUILD_PYTHON "Build the pybind11 module brickfit._core" ${_bf_python_default})
option(BRICKFIT_BUILD_TESTS "Build the GoogleTest tests of the C++ core" OFF)
option(BRICKFIT_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks" OFF)
option(BRICKFIT_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(BRICKFIT_SANITIZE)
  # Every target of this build (core, tests, module): errors abort (no recovery), frames kept.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BRICKFIT_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(cpp)

if(BRICKFIT_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  python_add_library(_core MODULE
    python/bindings/module.cpp
    python/bindings/numpy_io.cpp
    python/bindings/bind_types.cpp
    python/bindings/bind_pipeline.cpp
    python/bindings/bind_tracker.cpp
    python/bindings/bind_multi.cpp
    python/bindings/bind_multi_target.cpp
    python/bindings/bind_noise.cpp
    WITH_SOABI)
  target_link_libraries(_core PRIVATE brickfit::core pybind11::headers)
  target_compile_definitions(_core PRIVATE BRICKFIT_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core DESTINATION brickfit)
endif()

if(BRICKFIT_BUILD_BENCHMARKS)
  add_subdirectory(bench/cpp)
endif()
