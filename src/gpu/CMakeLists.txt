# The Vulkan runtime: device, memory, pipelines (the embedded SPIR-V), streams with barrier
# tracking, and device profiles (the embedded profiles/*.json; nlohmann-json reads them).
find_package(nlohmann_json 3 REQUIRED)
focustune_layer(gpu DEPENDS common storage PUBLIC_LIBRARIES Vulkan::Vulkan
  PRIVATE_LIBRARIES focustune_shaders nlohmann_json::nlohmann_json)
include(${PROJECT_SOURCE_DIR}/cmake/Profiles.cmake)
focustune_embed_profiles(focustune_gpu ${PROJECT_SOURCE_DIR}/profiles)
