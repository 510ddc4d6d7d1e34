cmake_minimum_required(VERSION 3.20)
project(focustune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FOCUSTUNE_BUILD_TESTS "Build the unit tests" ON)
option(FOCUSTUNE_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark and OpenBLAS)" ON)
option(FOCUSTUNE_WERROR "Treat warnings as errors" ON)
option(FOCUSTUNE_FUZZ "Build the libFuzzer targets (clang only; tools/fuzz.sh)" OFF)

# -Wno-missing-field-initializers: the Vulkan idiom `VkFoo info{VK_STRUCTURE_TYPE_FOO};` value-
# initialises every other member by the language rule; warning on it would only add noise.
set(FOCUSTUNE_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
if(FOCUSTUNE_WERROR)
  list(APPEND FOCUSTUNE_WARNINGS -Werror)
endif()

find_package(Vulkan REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# ONNX's protobuf bindings read XFeat's .onnx; libzip opens PyTorch's .pt archives.
find_package(Protobuf REQUIRED)
find_package(ONNX CONFIG REQUIRED)
# Debian's libzip CMake config wants the zipcmp tools installed; pkg-config does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

include(cmake/Shaders.cmake)
focustune_embed_shaders(focustune_shaders ${CMAKE_CURRENT_SOURCE_DIR}/shaders)

# One target per layer of src/ (cmake/Layers.cmake), bottom-up in src/CMakeLists.txt.
include(cmake/Layers.cmake)
add_subdirectory(src)

# The embedding example, built here against the library target; tests also build it as an
# outside project against the installed package.
add_executable(localize_ppm ${CMAKE_CURRENT_SOURCE_DIR}/examples/localize/localize_ppm.c)
target_link_libraries(localize_ppm PRIVATE focustune_c)

# cmake --install: the embedding library, its headers, the command, a CMake package
# (find_package(focustune) -> focustune::focustune) and a pkg-config file.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS focustune_c EXPORT focustuneTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS focustune_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/focustune DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT focustuneTargets NAMESPACE focustune:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/focustune)
configure_package_config_file(cmake/focustuneConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/focustuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/focustune)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/focustuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/focustuneConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/focustuneConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/focustune)
configure_file(cmake/focustune.pc.in ${CMAKE_CURRENT_BINARY_DIR}/focustune.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/focustune.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(FOCUSTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FOCUSTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FOCUSTUNE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
