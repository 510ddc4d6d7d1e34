# Errors, fp16 conversion, numerics, statistics, JSON writing, seeds and the version: plain C++.
focustune_layer(common PUBLIC_LIBRARIES Eigen3::Eigen Threads::Threads)
# Where the shared data (weights, datasets) lives unless FOCUSTUNE_SHARED or --shared says otherwise.
target_compile_definitions(focustune_common PRIVATE FOCUSTUNE_DEFAULT_SHARED="${PROJECT_SOURCE_DIR}/../shared")
# The revision `--version` and ft_version() report, refreshed at every build (cmake/GitRevision.cmake).
set(revision_cpp ${PROJECT_BINARY_DIR}/generated/git_revision.cpp)
set(revision_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${revision_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${revision_args})
add_custom_target(focustune_revision COMMAND ${CMAKE_COMMAND} ${revision_args} BYPRODUCTS ${revision_cpp} COMMENT "" VERBATIM)
target_sources(focustune_common PRIVATE ${revision_cpp})
add_dependencies(focustune_common focustune_revision)
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS FOCUSTUNE_VERSION="${PROJECT_VERSION}")
