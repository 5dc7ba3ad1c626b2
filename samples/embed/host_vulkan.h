// host_vulkan.h — what a host engine does before it hands its device to
// rtmesh (rtm::engine::Context::adopt): its own instance (optionally with the
// validation layer and its own debug messenger), its own choice of physical
// device and queue, its own device. The engine destroys none of it; the host
// destroys it after the engine is gone. Raw Vulkan only, so it builds against
// an installed rtmesh as well as in the tree (samples/embed, and the engine
// test of the embedding case, tests/engine/external_test.cpp).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "engine/gpu/context.h"

namespace host {

struct VulkanOptions {
  const char* application_name = "host";
  /// VK_LAYER_KHRONOS_validation and VK_EXT_debug_utils on the instance.
  bool validation = false;
  /// The host's own messenger (instance creation to destruction), when set.
  PFN_vkDebugUtilsMessengerCallbackEXT callback = nullptr;
  void* user_data = nullptr;
  /// Try CPU devices (lavapipe) first, so pictures are the same everywhere;
  /// otherwise the first device with a graphics queue.
  bool prefer_cpu = true;
};

struct Vulkan {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger = nullptr;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties{};
  uint32_t queue_family = 0;
  uint32_t physical_device_count = 0;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  bool fill_mode_non_solid = false;
};

inline bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

/// Destroys what create() made, device first. Safe on a partly made Vulkan.
inline void destroy(Vulkan& v) {
  if (v.device) {
    vkDeviceWaitIdle(v.device);
    vkDestroyDevice(v.device, nullptr);
  }
  if (v.messenger && v.destroy_messenger) v.destroy_messenger(v.instance, v.messenger, nullptr);
  if (v.instance) vkDestroyInstance(v.instance, nullptr);
  v = Vulkan{};
}

/// Instance, messenger, device and queue. On failure returns false with a
/// one-line reason in `error`, and leaves nothing behind.
inline bool create(const VulkanOptions& o, Vulkan& v, std::string& error) {
  auto fail = [&](const std::string& why) {
    error = why;
    destroy(v);
    return false;
  };
  if (o.validation && !has_layer("VK_LAYER_KHRONOS_validation"))
    return fail("VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)");
  const VkDebugUtilsMessengerCreateInfoEXT mci{
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT, nullptr, 0,
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
      VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
          VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
      o.callback, o.user_data};
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO, nullptr, o.application_name, 1, "host", 1,
                        VK_API_VERSION_1_1};
  const char* layers[] = {"VK_LAYER_KHRONOS_validation"};
  const char* exts[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, o.callback ? &mci : nullptr, 0, &app,
                           o.validation ? 1u : 0u, layers, o.validation ? 1u : 0u, exts};
  if (VkResult r = vkCreateInstance(&ici, nullptr, &v.instance); r != VK_SUCCESS)
    return fail(std::string("vkCreateInstance: ") + rtm::engine::vk_result_name(r));
  if (o.callback) {
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(v.instance, "vkCreateDebugUtilsMessengerEXT"));
    v.destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(v.instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (!create_messenger || !v.destroy_messenger) return fail("VK_EXT_debug_utils functions not found");
    if (VkResult r = create_messenger(v.instance, &mci, nullptr, &v.messenger); r != VK_SUCCESS)
      return fail(std::string("vkCreateDebugUtilsMessengerEXT: ") + rtm::engine::vk_result_name(r));
  }
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(v.instance, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(v.instance, &n, devices.data());
  v.physical_device_count = n;
  // The host's own choice: a CPU device first when asked, else the first
  // Vulkan 1.1 device with a graphics queue.
  for (int pass = o.prefer_cpu ? 0 : 1; pass < 2 && !v.physical_device; ++pass)
    for (VkPhysicalDevice cand : devices) {
      VkPhysicalDeviceProperties props{};
      vkGetPhysicalDeviceProperties(cand, &props);
      if (props.apiVersion < VK_API_VERSION_1_1 || (pass == 0 && props.deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU))
        continue;
      uint32_t qn = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(cand, &qn, nullptr);
      std::vector<VkQueueFamilyProperties> qf(qn);
      vkGetPhysicalDeviceQueueFamilyProperties(cand, &qn, qf.data());
      for (uint32_t i = 0; i < qn && !v.physical_device; ++i)
        if (qf[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) v.physical_device = cand, v.queue_family = i, v.properties = props;
      if (v.physical_device) break;
    }
  if (!v.physical_device) return fail("no Vulkan 1.1 device with a graphics queue (Debian: mesa-vulkan-drivers)");
  VkPhysicalDeviceFeatures supported{};
  vkGetPhysicalDeviceFeatures(v.physical_device, &supported);
  VkPhysicalDeviceFeatures features{};
  features.fillModeNonSolid = supported.fillModeNonSolid;
  v.fill_mode_non_solid = features.fillModeNonSolid == VK_TRUE;
  const float priority = 1.0f;
  const VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, nullptr, 0, v.queue_family, 1,
                                    &priority};
  const VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, nullptr, 0, 1, &qci, 0, nullptr, 0, nullptr,
                               &features};
  if (VkResult r = vkCreateDevice(v.physical_device, &dci, nullptr, &v.device); r != VK_SUCCESS)
    return fail(std::string("vkCreateDevice: ") + rtm::engine::vk_result_name(r));
  vkGetDeviceQueue(v.device, v.queue_family, 0, &v.queue);
  return true;
}

/// The handles rtm::engine::Context::adopt takes.
inline rtm::engine::ExternalHandles external_handles(const Vulkan& v, bool install_debug_messenger) {
  rtm::engine::ExternalHandles h;
  h.instance = v.instance;
  h.physical_device = v.physical_device;
  h.device = v.device;
  h.queue = v.queue;
  h.queue_family = v.queue_family;
  h.api_version = VK_API_VERSION_1_1;
  h.fill_mode_non_solid_enabled = v.fill_mode_non_solid;
  h.install_debug_messenger = install_debug_messenger;
  return h;
}

}  // namespace host
