find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(brickfit_core_tests
  test_pose.cpp
  test_camera.cpp
  test_depth_noise.cpp
  test_segmentation.cpp
  test_sampled_segmentation.cpp
  test_colour_labeller.cpp
  test_footprint.cpp
  test_part_fit.cpp
  test_multi_target.cpp
  test_model.cpp
  test_icp.cpp
  test_refine.cpp
  test_initialization.cpp
  test_kalman.cpp
  test_tracker.cpp)
target_link_libraries(brickfit_core_tests PRIVATE brickfit::testing GTest::gtest_main)
target_compile_options(brickfit_core_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
gtest_discover_tests(brickfit_core_tests DISCOVERY_TIMEOUT 60)

# Not a test: 10,000 updates for LeakSanitizer / valgrind (make leak-check).
add_executable(brickfit_leak_check leak_check.cpp)
target_link_libraries(brickfit_leak_check PRIVATE brickfit::testing)
target_compile_options(brickfit_leak_check PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

# Heap allocations per update in steady state: the C allocator interposed, so not beside a
# sanitizer's (which interposes it too).
if(NOT BRICKFIT_SANITIZE)
  add_executable(brickfit_allocation_tests test_allocations.cpp)
  target_link_libraries(brickfit_allocation_tests PRIVATE brickfit::testing GTest::gtest_main)
  target_compile_options(brickfit_allocation_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  gtest_discover_tests(brickfit_allocation_tests DISCOVERY_TIMEOUT 60)
endif()
