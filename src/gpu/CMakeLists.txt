# The Vulkan runtime: device, memory, pipelines (the embedded SPIR-V), streams with barrier tracking.
focustune_layer(gpu DEPENDS common PUBLIC_LIBRARIES Vulkan::Vulkan PRIVATE_LIBRARIES focustune_shaders)
