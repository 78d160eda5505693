# brickfit_core: the C++ perception library (segmentation, model generation, ICP,
# initialisation, Kalman filter, tracker). Builds on its own: cmake -S cpp -B build/core
cmake_minimum_required(VERSION 3.18...3.31)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  include(cmake/brickfit_version.cmake)
  project(brickfit_core VERSION ${BRICKFIT_VERSION} LANGUAGES C CXX)
  option(BRICKFIT_BUILD_TESTS "Build the GoogleTest tests of the C++ core" ON)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# PCL's config drags in VTK, whose Debian targets need MPI::MPI_C (enabled only with the C language); we use
# none of VTK, so keep it out. CMake 4 policies raised by PCL's and Boost's configs:
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
foreach(_policy CMP0144 CMP0167 CMP0074)
  if(POLICY ${_policy})
    cmake_policy(SET ${_policy} NEW)
    set(CMAKE_POLICY_DEFAULT_${_policy} NEW)  # also inside PCL's config, which resets policies
  endif()
endforeach()
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search registration)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(brickfit_core STATIC
  src/camera.cpp
  src/depth_noise.cpp
  src/brick.cpp
  src/pose.cpp
  src/segmentation.cpp
  src/colour_table.cpp
  src/colour_labeller.cpp
  src/footprint.cpp
  src/part_fit.cpp
  src/multi_target.cpp
  src/sampled_component.cpp
  src/model.cpp
  src/icp.cpp
  src/refine.cpp
  src/initialization.cpp
  src/kalman.cpp
  src/checks.cpp
  src/tracker.cpp)
add_library(brickfit::core ALIAS brickfit_core)
target_compile_features(brickfit_core PUBLIC cxx_std_17)
set_target_properties(brickfit_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_include_directories(brickfit_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PCL's include dirs are marked SYSTEM so that warnings inside PCL and Boost headers are not ours.
target_include_directories(brickfit_core SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(brickfit_core PUBLIC
  Eigen3::Eigen ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
  ${PCL_REGISTRATION_LIBRARIES} opencv_core opencv_imgproc)
target_compile_options(brickfit_core PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE code as instantiated by PCL's SVD
# transformation estimator (Eigen/PCL headers, not this code).
# The depth noise repeats numpy's arithmetic operation by operation: no fused multiply-adds
# (Clang contracts by default; GCC does not in ISO mode, but a -march with FMA may change that).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/depth_noise.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/icp.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
endif()

# Synthetic RGB-D frames (a ray-cast brick on the ground) for the tests and benchmarks.
if(BRICKFIT_BUILD_TESTS OR BRICKFIT_BUILD_BENCHMARKS)
  add_library(brickfit_testing STATIC testing/synthetic.cpp)
  add_library(brickfit::testing ALIAS brickfit_testing)
  target_include_directories(brickfit_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)
  target_link_libraries(brickfit_testing PUBLIC brickfit::core)
endif()

if(BRICKFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
