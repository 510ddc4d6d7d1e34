# The layers, bottom-up: a layer may name only the ones above it in this list (cmake/Layers.cmake).
# Each folder's CMakeLists.txt says what it is built from and what it depends on.
foreach(layer common geometry image storage weights scene records eval pose gpu nn head backbone train map mapping localize io debug jobs
              cpu_reference selfcheck capi cli python)
  add_subdirectory(${layer})
endforeach()

# Everything below the command, the C API and the Python module, for the tests, benchmarks and fuzzers.
add_library(focustune INTERFACE)
get_property(all_layers GLOBAL PROPERTY FOCUSTUNE_LAYERS)
foreach(layer ${all_layers})
  get_property(t GLOBAL PROPERTY FOCUSTUNE_LAYER_TARGET_${layer})
  if(NOT layer STREQUAL "capi" AND NOT layer STREQUAL "cli" AND NOT layer STREQUAL "python")
    target_link_libraries(focustune INTERFACE ${t})
  endif()
endforeach()
