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
# The compiler and flags the maps of this build are made with (the recorded-hash check keys on it).
string(STRIP "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS}"
       FOCUSTUNE_BUILD_FINGERPRINT)
target_compile_definitions(focustune_tests PRIVATE
  FOCUSTUNE_TEST_SHARED="${CMAKE_SOURCE_DIR}/../shared"
  FOCUSTUNE_CLI_PATH="$<TARGET_FILE:focustune_cli>"
  FOCUSTUNE_EXAMPLE_PATH="$<TARGET_FILE:localize_ppm>"
  FOCUSTUNE_BINARY_DIR="${CMAKE_BINARY_DIR}"
  FOCUSTUNE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FOCUSTUNE_BUILD_FINGERPRINT="${FOCUSTUNE_BUILD_FINGERPRINT}")
add_dependencies(focustune_tests focustune_cli localize_ppm)

# Tests run on lavapipe (Mesa's Vulkan-on-CPU) with the Khronos validation layer and
# synchronisation validation on; any message fails the test (tests/gpu_test.h). Every context and
# command of the suite keeps its pipeline cache in the build folder, never in the user's.
gtest_discover_tests(focustune_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "FOCUSTUNE_VALIDATION=sync;FOCUSTUNE_DEVICE=$ENV{FOCUSTUNE_TEST_DEVICE};FOCUSTUNE_PIPELINE_CACHE=${CMAKE_BINARY_DIR}/test_pipeline_cache"
             TIMEOUT 600)

# The layering holds at compile time (cmake/Layers.cmake): each case compiles a file holding only
# `#include "HEADER"` against LAYER's include root, the one the build gives that layer's sources,
# and must fail because the header is not found; the allowed header beside it must compile, so the
# failure is the layering's and not the probe's.
get_target_property(FOCUSTUNE_EIGEN_INCLUDES Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
function(focustune_include_probe layer header allowed)
  foreach(h ${header} ${allowed})
    if(NOT EXISTS ${CMAKE_SOURCE_DIR}/src/${h})
      message(FATAL_ERROR "layering probe: src/${h} does not exist (renamed?), so the probe would prove nothing")
    endif()
  endforeach()
  focustune_layer_includes(${layer} root)
  string(REGEX REPLACE "[^A-Za-z0-9]+" "_" tag "${header}")
  string(REGEX REPLACE "[^A-Za-z0-9]+" "_" allowed_tag "${allowed}")
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/layering)
  file(WRITE ${dir}/${layer}_forbidden_${tag}.cpp "#include \"${header}\"\n")
  file(WRITE ${dir}/${layer}_allowed_${allowed_tag}.cpp "#include \"${allowed}\"\n")
  set(compile ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${root} -isystem ${FOCUSTUNE_EIGEN_INCLUDES}
              -idirafter ${Vulkan_INCLUDE_DIRS})
  add_test(NAME Layering.${layer}_cannot_include_${tag} COMMAND ${compile} ${dir}/${layer}_forbidden_${tag}.cpp)
  # gcc: "HEADER: No such file or directory"; clang: "'HEADER' file not found".
  set_tests_properties(Layering.${layer}_cannot_include_${tag} PROPERTIES
    PASS_REGULAR_EXPRESSION "${header}'?(: No such file or directory| file not found)")
  if(NOT TEST Layering.${layer}_can_include_${allowed_tag})
    add_test(NAME Layering.${layer}_can_include_${allowed_tag} COMMAND ${compile} ${dir}/${layer}_allowed_${allowed_tag}.cpp)
  endif()
endfunction()
focustune_include_probe(io gpu/context.h io/colmap_model.h)
focustune_include_probe(common nn/dtype.h common/half.h)
focustune_include_probe(nn backbone/backbone.h nn/ops/gemm.h)
focustune_include_probe(debug localize/localizer.h debug/eval_pictures.h)
focustune_include_probe(debug mapping/map_scene.h debug/map_pictures.h)
focustune_include_probe(mapping localize/localizer.h mapping/training_buffer.h)
focustune_include_probe(localize mapping/map_scene.h localize/localizer.h)
focustune_include_probe(train cpu_reference/adamw.h train/head_trainer.h)
# The runtime (what libfocustune.so is made of) never sees the tools' readers, codecs or pictures.
focustune_include_probe(mapping io/image_file.h mapping/map_inputs.h)
focustune_include_probe(localize io/image_file.h localize/localizer.h)
focustune_include_probe(backbone io/onnx_model.h backbone/backbone.h)
focustune_include_probe(mapping debug/map_pictures.h mapping/map_observer.h)

# The Python module (src/python) through pytest, with Debian's python3 (numpy, pytest and PIL are
# its packages), the module from the build tree and the command for the files it compares with.
if(TARGET focustune_python)
  find_program(FOCUSTUNE_PYTEST_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT FOCUSTUNE_PYTEST_PYTHON)
    set(FOCUSTUNE_PYTEST_PYTHON ${Python3_EXECUTABLE})
  endif()
  add_test(NAME Python.Module COMMAND ${FOCUSTUNE_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider
                                      ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:focustune_python>;FOCUSTUNE_CLI=$<TARGET_FILE:focustune_cli>;FOCUSTUNE_SHARED=${CMAKE_SOURCE_DIR}/../shared;FOCUSTUNE_VALIDATION=1")
endif()

# Every include within its layer's reach, each layer declaring what it uses, and the README's
# layer graph the one the build has.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME Layering.GraphAndIncludesMatchTheDeclarations
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_layers.py --readme ${CMAKE_SOURCE_DIR}/README.md)

# Mapping stays a pipeline of small steps (README "Layout"): no function of src/mapping longer than
# about a screen.
add_test(NAME Architecture.MappingFunctionsAreShort
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/function_lengths.py --max 60 ${CMAKE_SOURCE_DIR}/src/mapping)

# The Slurm recipe (tools/slurm/) on a real one-node Slurm that each case starts and stops itself
# (tools/slurm/local_cluster.sh): array job + merge = the one-process map, bit for bit, also with
# a task requeued mid-training. Skipped (exit 77, said loudly) where Slurm cannot start.
foreach(slurm_case merge requeue)
  if(slurm_case STREQUAL merge)
    set(slurm_name Slurm.ArrayJobAndMergeGiveTheOneProcessMap)
  else()
    set(slurm_name Slurm.RequeuedTaskGoesOnFromItsCheckpoint)
  endif()
  add_test(NAME ${slurm_name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm.sh ${slurm_case}
                                      $<TARGET_FILE:focustune_cli> ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/../shared)
  set_tests_properties(${slurm_name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 ENVIRONMENT
    "FOCUSTUNE_VALIDATION=sync;FOCUSTUNE_PIPELINE_CACHE=${CMAKE_BINARY_DIR}/test_pipeline_cache")
endforeach()
