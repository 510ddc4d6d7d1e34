find_package(GTest REQUIRED)
include(GoogleTest)

# One executable; ctest runs each test case as its own process (gtest_discover_tests), so a
# Vulkan or validation failure is charged to the test that caused it.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(focustune_tests ${TEST_SOURCES})
target_include_directories(focustune_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
# OpenCV: tests write images (synthetic scenes, PPM queries) with the same codecs the loader uses.
target_link_libraries(focustune_tests PRIVATE focustune focustune_c ${OpenCV_LIBS} GTest::gtest_main GTest::gmock)
target_include_directories(focustune_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(focustune_tests PRIVATE ${FOCUSTUNE_WARNINGS})
target_compile_definitions(focustune_tests PRIVATE
  FOCUSTUNE_TEST_SHARED="${CMAKE_SOURCE_DIR}/../shared"
  FOCUSTUNE_CLI_PATH="$<TARGET_FILE:focustune_cli>"
  FOCUSTUNE_EXAMPLE_PATH="$<TARGET_FILE:localize_ppm>"
  FOCUSTUNE_BINARY_DIR="${CMAKE_BINARY_DIR}"
  FOCUSTUNE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(focustune_tests focustune_cli localize_ppm)

# Tests run on lavapipe (Mesa's Vulkan-on-CPU) with the Khronos validation layer and
# synchronisation validation on; any message fails the test (tests/gpu_test.h).
gtest_discover_tests(focustune_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "FOCUSTUNE_VALIDATION=sync;FOCUSTUNE_DEVICE=$ENV{FOCUSTUNE_TEST_DEVICE}"
             TIMEOUT 600)
