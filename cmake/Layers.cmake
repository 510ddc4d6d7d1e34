# The architecture, enforced by the build (README "Layers", docs/architecture.md). Every folder of
# src/ is one layer, declared in its own CMakeLists.txt:
#
#   focustune_layer(io DEPENDS common geometry image [KIND STATIC|SHARED|MODULE|EXECUTABLE] [TARGET name]
#                   [PUSH_CONSTANTS] [PUBLIC_LIBRARIES ...] [PRIVATE_LIBRARIES ...])
#
# A layer is one target (the static library focustune_<name> unless KIND and TARGET say otherwise)
# made of the folder's sources, subfolders included. It links the layers it names, and it compiles
# with an include path that holds only itself and the layers below it (what it names, and what
# those name, down to common): a folder of symbolic links, build/layer_includes/<name>/. Including
# any other layer's header is a compile error ("fatal error: gpu/context.h: No such file or
# directory"), which tests/CMakeLists.txt shows for a few forbidden pairs.
#
# PUSH_CONSTANTS: the layer dispatches kernels, so it sees the push-constant structs it fills
# (shaders/include/push_constants/, shared with the shaders).
#
# A layer can name only layers declared before it (src/CMakeLists.txt adds them bottom-up), so the
# graph has no cycle. DEPENDS lists exactly the layers whose headers the layer includes directly:
# tools/check_layers.py reads these calls, checks every #include against them and draws the graph
# in the README, and a test runs it.

function(focustune_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 L "PUSH_CONSTANTS" "KIND;TARGET" "DEPENDS;PUBLIC_LIBRARIES;PRIVATE_LIBRARIES")
  if(NOT L_KIND)
    set(L_KIND STATIC)
  endif()
  if(NOT L_TARGET)
    set(L_TARGET focustune_${name})
  endif()

  set(below "")
  foreach(dep ${L_DEPENDS})
    get_property(known GLOBAL PROPERTY FOCUSTUNE_LAYER_TARGET_${dep})
    if(NOT known)
      message(FATAL_ERROR "layer '${name}' depends on '${dep}', which is not a layer declared before it")
    endif()
    get_property(dep_below GLOBAL PROPERTY FOCUSTUNE_LAYER_BELOW_${dep})
    list(APPEND below ${dep} ${dep_below})
  endforeach()
  list(REMOVE_DUPLICATES below)
  set_property(GLOBAL PROPERTY FOCUSTUNE_LAYER_BELOW_${name} "${below}")
  set_property(GLOBAL PROPERTY FOCUSTUNE_LAYER_TARGET_${name} ${L_TARGET})
  set_property(GLOBAL APPEND PROPERTY FOCUSTUNE_LAYERS ${name})

  # The include root: a link per visible layer, so `#include "io/x.h"` finds src/io/x.h and
  # `#include "gpu/context.h"` finds nothing when gpu is not below this layer.
  set(root ${CMAKE_BINARY_DIR}/layer_includes/${name})
  file(REMOVE_RECURSE ${root})
  file(MAKE_DIRECTORY ${root})
  foreach(visible ${name} ${below})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${visible} ${root}/${visible} SYMBOLIC)
  endforeach()
  set_property(GLOBAL PROPERTY FOCUSTUNE_LAYER_INCLUDES_${name} ${root})

  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  set(dep_targets "")
  foreach(dep ${L_DEPENDS})
    get_property(t GLOBAL PROPERTY FOCUSTUNE_LAYER_TARGET_${dep})
    list(APPEND dep_targets ${t})
  endforeach()

  if(NOT sources)  # headers only (geometry)
    add_library(${L_TARGET} INTERFACE)
    target_link_libraries(${L_TARGET} INTERFACE ${dep_targets} ${L_PUBLIC_LIBRARIES})
    return()
  endif()
  if(L_KIND STREQUAL "EXECUTABLE")
    add_executable(${L_TARGET} ${sources})
  elseif(L_KIND STREQUAL "MODULE")  # a plug-in another program loads (the Python module)
    add_library(${L_TARGET} MODULE ${sources})
  else()
    add_library(${L_TARGET} ${L_KIND} ${sources})
  endif()
  target_include_directories(${L_TARGET} PRIVATE ${root})
  if(L_PUSH_CONSTANTS)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/shaders/include/push_constants ${root}/push_constants SYMBOLIC)
  endif()
  target_compile_options(${L_TARGET} PRIVATE ${FOCUSTUNE_WARNINGS})
  if(L_KIND STREQUAL "STATIC")
    # Static layers end up inside the command, the tests and libfocustune.so: what a layer links
    # (its layers and libraries) goes with it.
    target_link_libraries(${L_TARGET} PUBLIC ${dep_targets} ${L_PUBLIC_LIBRARIES} PRIVATE ${L_PRIVATE_LIBRARIES})
  else()
    # The shared library, the Python module and the command carry their layers inside and export
    # none of them.
    target_link_libraries(${L_TARGET} PUBLIC ${L_PUBLIC_LIBRARIES} PRIVATE ${dep_targets} ${L_PRIVATE_LIBRARIES})
  endif()
endfunction()

# The include root of a declared layer, for targets compiled as if they were in it.
function(focustune_layer_includes name out_var)
  get_property(root GLOBAL PROPERTY FOCUSTUNE_LAYER_INCLUDES_${name})
  set(${out_var} ${root} PARENT_SCOPE)
endfunction()
