# libFuzzer targets for every file reader (tools/fuzz.sh builds and runs them). clang only: the
# library itself must be compiled with -fsanitize=fuzzer-no-link for coverage, which fuzz.sh
# sets in CMAKE_CXX_FLAGS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FOCUSTUNE_FUZZ needs clang (libFuzzer); use tools/fuzz.sh")
endif()

# Only the readers under test (and what they include), not the whole library: the instrumented
# build takes a minute or two instead of ~8 on 2 cores, so CI can afford a smoke run of every
# target (tools/test.sh).
set(FUZZ_READER_SOURCES
  src/common/error.cpp src/head/head_spec.cpp src/map/map_file.cpp src/map/embedded_backbone.cpp
  src/mapping/checkpoint.cpp src/common/half.cpp src/common/parse_number.cpp
  src/storage/atomic_file.cpp src/storage/binary_writer.cpp src/storage/text_lines.cpp
  src/weights/architecture.cpp src/weights/conv_weights.cpp
  src/io/colmap_model.cpp src/io/nvm_model.cpp src/io/onnx_model.cpp
  src/io/pose_file.cpp src/io/torch_state_dict.cpp)
list(TRANSFORM FUZZ_READER_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/)
add_library(focustune_readers STATIC ${FUZZ_READER_SOURCES})
target_include_directories(focustune_readers PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(focustune_readers PUBLIC Eigen3::Eigen PRIVATE onnx_proto PkgConfig::LIBZIP)

# The test-side .pt writer (seeds, and fuzz_torch's wrapped pickles).
add_library(focustune_fuzz_support STATIC ${CMAKE_SOURCE_DIR}/tests/torch_pt_writer.cpp)
target_include_directories(focustune_fuzz_support
  PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focustune_fuzz_support PUBLIC focustune_readers PkgConfig::LIBZIP)

file(GLOB FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${FUZZ_TARGET_SOURCES})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE focustune_fuzz_support onnx_proto)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE focustune_fuzz_support onnx_proto)
