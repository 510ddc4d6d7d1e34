# libfocustune.so, the embedding library: the C API (include/focustune/focustune.h) over the
# runtime layers (localization and mapping from memory) in a shared object that exports nothing
# else and links only Vulkan and the C/C++ runtime; the tools' layers never reach it.
focustune_layer(capi KIND SHARED TARGET focustune_c DEPENDS common geometry gpu image localize mapping scene)
set_target_properties(focustune_c PROPERTIES OUTPUT_NAME focustune EXPORT_NAME focustune VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(focustune_c
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# Only what the C API needs is linked (--as-needed drops a library nothing references), and only
# the C API is exported (exports.map); tests/test_c_api.cpp checks both on the built file.
target_link_options(focustune_c PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined -Wl,--as-needed
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
set_property(TARGET focustune_c APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
set_target_properties(focustune_c PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
