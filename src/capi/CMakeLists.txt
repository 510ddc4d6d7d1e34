# libfocustune.so, the embedding library: the C API (include/focustune/focustune.h) in a shared
# object that exports nothing else; the layers and their dependencies stay inside it.
focustune_layer(capi KIND SHARED TARGET focustune_c DEPENDS backbone common gpu image localize)
set_target_properties(focustune_c PROPERTIES OUTPUT_NAME focustune EXPORT_NAME focustune VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(focustune_c
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_options(focustune_c PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(focustune_c PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
