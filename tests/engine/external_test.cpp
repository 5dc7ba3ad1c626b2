// The embedding case (docs/DESIGN.md "Runtime and threading"): a host creates the
// instance and device with raw Vulkan, hands them to the engine, and destroys
// them itself after the engine is gone.
#include <gtest/gtest.h>

#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/rt/rt_mesh_instance.h"
#include "rt_scene.h"
#include "test_scene.h"

namespace rtm::engine {
namespace {

// The host's own messenger, covering instance creation to destruction.
struct HostLog {
  std::mutex mutex;
  std::vector<std::string> messages;
};

VKAPI_ATTR VkBool32 VKAPI_CALL host_callback(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<HostLog*>(user);
  std::lock_guard lock(log->mutex);
  log->messages.emplace_back(data && data->pMessage ? data->pMessage : "?");
  return VK_FALSE;
}

bool layer_installed(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

TEST(External, HostOwnedInstanceAndDevice) {
  ASSERT_TRUE(layer_installed("VK_LAYER_KHRONOS_validation"))
      << "VK_LAYER_KHRONOS_validation is required for the engine tests (Debian: vulkan-validationlayers)";
  HostLog log;
  VkDebugUtilsMessengerCreateInfoEXT mci{};
  mci.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = host_callback;
  mci.pUserData = &log;

  // ---- host: instance
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "host";
  app.apiVersion = VK_API_VERSION_1_1;
  const char* layers[] = {"VK_LAYER_KHRONOS_validation"};
  const char* exts[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  VkInstanceCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ici.pNext = &mci;
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = 1;
  ici.ppEnabledLayerNames = layers;
  ici.enabledExtensionCount = 1;
  ici.ppEnabledExtensionNames = exts;
  VkInstance instance = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateInstance(&ici, nullptr, &instance), VK_SUCCESS);
  auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
  auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
  ASSERT_TRUE(create_messenger && destroy_messenger);
  VkDebugUtilsMessengerEXT host_messenger = VK_NULL_HANDLE;
  ASSERT_EQ(create_messenger(instance, &mci, nullptr, &host_messenger), VK_SUCCESS);

  // ---- host: the first device with a graphics queue (any type), its own choice
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> pds(n);
  vkEnumeratePhysicalDevices(instance, &n, pds.data());
  VkPhysicalDevice pd = VK_NULL_HANDLE;
  uint32_t family = 0;
  for (VkPhysicalDevice cand : pds) {
    uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(cand, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qf(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(cand, &qn, qf.data());
    for (uint32_t i = 0; i < qn && !pd; ++i)
      if (qf[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
        pd = cand;
        family = i;
      }
    if (pd) break;
  }
  ASSERT_NE(pd, VK_NULL_HANDLE) << "no device with a graphics queue";
  VkPhysicalDeviceFeatures supported{};
  vkGetPhysicalDeviceFeatures(pd, &supported);
  VkPhysicalDeviceFeatures features{};
  features.fillModeNonSolid = supported.fillModeNonSolid;
  const float prio = 1.0f;
  VkDeviceQueueCreateInfo qci{};
  qci.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qci.queueFamilyIndex = family;
  qci.queueCount = 1;
  qci.pQueuePriorities = &prio;
  VkDeviceCreateInfo dci{};
  dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.pEnabledFeatures = &features;
  VkDevice device = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateDevice(pd, &dci, nullptr, &device), VK_SUCCESS);
  VkQueue queue = VK_NULL_HANDLE;
  vkGetDeviceQueue(device, family, 0, &queue);

  // ---- engine on the host's handles
  {
    ExternalHandles h;
    h.instance = instance;
    h.physical_device = pd;
    h.device = device;
    h.queue = queue;
    h.queue_family = family;
    h.api_version = VK_API_VERSION_1_1;
    h.fill_mode_non_solid_enabled = features.fillModeNonSolid == VK_TRUE;
    h.install_debug_messenger = true;
    auto ctx = Context::adopt(h);
    ASSERT_TRUE(ctx.ok()) << ctx.error().message;
    EXPECT_FALSE((*ctx)->owns_handles());
    {
      auto dev = Device::create(**ctx);
      ASSERT_TRUE(dev.ok()) << dev.error().message;
      auto ren = Renderer::create(**dev);
      ASSERT_TRUE(ren.ok()) << ren.error().message;
      EXPECT_EQ((*ren)->wireframe_supported(), h.fill_mode_non_solid_enabled);
      const test::Mesh m = test::icosphere(3);
      auto mesh = upload_mesh(**dev, m.vertices, m.indices);
      ASSERT_TRUE(mesh.ok()) << mesh.error().message;
      auto target = (*ren)->create_target(256, 256);
      ASSERT_TRUE(target.ok()) << target.error().message;
      DrawParams p;
      p.view_proj = test::front_camera();
      p.chart_colors = true;
      auto drawn = (*ren)->draw_indexed(*target, *mesh, p);
      ASSERT_TRUE(drawn.ok()) << drawn.error().message;
      auto img = (*ren)->read_back(*target);
      ASSERT_TRUE(img.ok()) << img.error().message;
      ASSERT_TRUE(write_png(*img, test::output_path("external_device.png")).ok());
      const auto bg = test::to_rgba8(p.clear_color);
      EXPECT_FALSE(test::near_color(img->pixel(128, 128), bg));
      EXPECT_TRUE(test::near_color(img->pixel(0, 0), bg));
      EXPECT_TRUE(test::near_color(img->pixel(255, 255), bg));

      // An RT mesh instance on the host's device: worker rebuild, swap, draw.
      auto prim = test::baked_primitive("spot.obj");
      ASSERT_TRUE(prim.ok()) << prim.error().message;
      auto inst = RtMeshInstance::create(**dev, std::move(prim).value(), {Selection{0.4f, 0.0f}});
      ASSERT_TRUE(inst.ok()) << inst.error().message;
      const uint64_t id = (*inst)->post({0.2f, 0.0f});
      ASSERT_TRUE((*inst)->wait_shown(id).ok());
      p.view_proj = test::fit_camera((*inst)->center(), (*inst)->radius(), {0.5f, 0.2f, 1.0f});
      auto drawn2 = draw_instance(**ren, *target, **inst, p);
      ASSERT_TRUE(drawn2.ok()) << drawn2.error().message;
      auto img2 = (*ren)->read_back(*target);
      ASSERT_TRUE(img2.ok()) << img2.error().message;
      ASSERT_TRUE(write_png(*img2, test::output_path("external_device_rt_mesh.png")).ok());
      EXPECT_FALSE(test::near_color(img2->pixel(128, 128), bg));
      EXPECT_TRUE(test::near_color(img2->pixel(0, 0), bg));
    }
    EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();
  }  // engine gone: the host's handles must still be valid

  // ---- host: its handles still work, then it destroys them itself
  EXPECT_EQ(vkDeviceWaitIdle(device), VK_SUCCESS);
  vkDestroyDevice(device, nullptr);
  destroy_messenger(instance, host_messenger, nullptr);
  vkDestroyInstance(instance, nullptr);
  std::string all;
  for (const auto& s : log.messages) all += s + "\n";
  EXPECT_TRUE(log.messages.empty()) << "host messenger recorded:\n" << all;
}

}  // namespace
}  // namespace rtm::engine
