# Kernel benchmarks: Google Benchmark, with OpenBLAS on the CPU as the reference in the same run.
find_package(benchmark REQUIRED)
find_path(OPENBLAS_INCLUDE_DIR cblas.h PATH_SUFFIXES openblas-pthread openblas
          HINTS /usr/include/x86_64-linux-gnu /usr/include/aarch64-linux-gnu)
find_library(OPENBLAS_LIBRARY NAMES openblas)
if(NOT OPENBLAS_INCLUDE_DIR OR NOT OPENBLAS_LIBRARY)
  message(FATAL_ERROR "benchmarks need OpenBLAS (Debian: libopenblas-dev), or -DFOCUSTUNE_BUILD_BENCHMARKS=OFF")
endif()

file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(focustune_bench ${BENCH_SOURCES})
# shaders/include: the push-constant headers shared with the shaders (bench_peak.cpp).
target_include_directories(focustune_bench PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/shaders/include
                           ${OPENBLAS_INCLUDE_DIR})
target_link_libraries(focustune_bench PRIVATE focustune benchmark::benchmark ${OPENBLAS_LIBRARY})
target_compile_options(focustune_bench PRIVATE ${FOCUSTUNE_WARNINGS})
target_compile_definitions(focustune_bench PRIVATE FOCUSTUNE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
