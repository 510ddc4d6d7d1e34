#pragma once
// Every Vulkan call that returns VkResult goes through FT_VK: a failure becomes a focustune::Error
// whose code says what happened (out of memory, device lost, ...) and whose message names the call.
#include <vulkan/vulkan.h>

#include <string>

#include "common/error.h"

namespace focustune::gpu {

const char* vk_result_name(VkResult result);
[[noreturn]] void throw_vk_error(VkResult result, const char* call, const char* file, int line);

}  // namespace focustune::gpu

#define FT_VK(call)                                                              \
  do {                                                                           \
    VkResult ft_vk_result_ = (call);                                             \
    if (ft_vk_result_ != VK_SUCCESS)                                             \
      ::focustune::gpu::throw_vk_error(ft_vk_result_, #call, __FILE__, __LINE__); \
  } while (0)
