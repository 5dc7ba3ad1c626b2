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
#include "host_vulkan.h"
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

TEST(External, HostOwnedInstanceAndDevice) {
  ASSERT_TRUE(host::has_layer("VK_LAYER_KHRONOS_validation"))
      << "VK_LAYER_KHRONOS_validation is required for the engine tests (Debian: vulkan-validationlayers)";
  // ---- host: instance with validation and its own messenger, the first
  // device with a graphics queue (any type, its own choice), device, queue
  HostLog log;
  host::VulkanOptions ho;
  ho.validation = true;
  ho.callback = host_callback;
  ho.user_data = &log;
  ho.prefer_cpu = false;
  host::Vulkan hv;
  std::string why;
  ASSERT_TRUE(host::create(ho, hv, why)) << why;

  // ---- engine on the host's handles
  {
    const ExternalHandles h = host::external_handles(hv, true);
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
  EXPECT_EQ(vkDeviceWaitIdle(hv.device), VK_SUCCESS);
  host::destroy(hv);
  std::string all;
  for (const auto& s : log.messages) all += s + "\n";
  EXPECT_TRUE(log.messages.empty()) << "host messenger recorded:\n" << all;
}

}  // namespace
}  // namespace rtm::engine
