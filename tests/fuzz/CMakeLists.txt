# libFuzzer targets for every file reader (tools/fuzz.sh builds and runs them). clang only: the
# library itself must be compiled with -fsanitize=fuzzer-no-link for coverage, which fuzz.sh
# sets in CMAKE_CXX_FLAGS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FOCUSTUNE_FUZZ needs clang (libFuzzer); use tools/fuzz.sh")
endif()

# The test-side .pt writer (seeds, and fuzz_torch's wrapped pickles).
add_library(focustune_fuzz_support STATIC ${CMAKE_SOURCE_DIR}/tests/torch_pt_writer.cpp)
target_include_directories(focustune_fuzz_support
  PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focustune_fuzz_support PUBLIC focustune PkgConfig::LIBZIP)

file(GLOB FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${FUZZ_TARGET_SOURCES})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE focustune_fuzz_support onnx_proto)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE focustune_fuzz_support onnx_proto)
