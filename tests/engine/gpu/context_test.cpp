// Context: instance + validation + messenger + device selection.
#include "engine/gpu/context.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "engine/gpu/device.h"

namespace rtm::engine {
namespace {

TEST(Context, HeadlessWithValidationPicksLavapipe) {
  ContextOptions opt;
  opt.validation = true;  // required: a missing layer fails here with the reason
  auto ctx = Context::create(opt);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  Context& c = **ctx;
  EXPECT_TRUE(c.validation_enabled());
  EXPECT_TRUE(c.has_debug_messenger());
  EXPECT_TRUE(c.owns_handles());
  EXPECT_NE(c.device(), VK_NULL_HANDLE);
  EXPECT_NE(c.queue(), VK_NULL_HANDLE);
  EXPECT_GE(c.api_version(), VK_API_VERSION_1_1);
  // Headless + prefer_cpu_device: lavapipe (a CPU device) wins.
  EXPECT_EQ(c.properties().deviceType, VK_PHYSICAL_DEVICE_TYPE_CPU) << c.properties().deviceName;
  EXPECT_EQ(c.debug_messages().count(), 0u) << c.debug_messages().to_string();
}

TEST(Context, LoaderInformationIsNotAFailure) {
  DebugMessages m;
  m.record({VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT,
            "Loader Message", "env var 'VK_INSTANCE_LAYERS' defined and adding layers \"VK_LAYER_KHRONOS_validation\""});
  m.record({VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT,
            "Loader Message", "loader error about an unrelated layer manifest"});
  m.record({VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT, "",
            "a general notice"});
  EXPECT_EQ(m.count(), 0u) << m.to_string();
  EXPECT_EQ(m.notes().size(), 3u);
  m.record({VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT,
            "VUID-x", "a validation warning"});
  m.record({VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
            "BestPractices-y", "a performance warning"});
  m.record({VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT, VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT, "",
            "a general error of the layer"});
  EXPECT_EQ(m.warning_count(), 2u);
  EXPECT_EQ(m.error_count(), 1u);
  EXPECT_EQ(m.to_string().find("VK_INSTANCE_LAYERS"), std::string::npos) << m.to_string();
}

TEST(Context, ValidationThroughVkInstanceLayersIsClean) {
  // The usual way people switch validation on: the loader adds the layer and
  // says so through the messenger. That must not count as a failure.
  const char* old = std::getenv("VK_INSTANCE_LAYERS");
  const std::string saved = old ? old : "";
  ::setenv("VK_INSTANCE_LAYERS", "VK_LAYER_KHRONOS_validation", 1);
  ContextOptions opt;
  opt.validation = true;
  auto ctx = Context::create(opt);
  if (old)
    ::setenv("VK_INSTANCE_LAYERS", saved.c_str(), 1);
  else
    ::unsetenv("VK_INSTANCE_LAYERS");
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();
}

TEST(Context, DebugMessagesAreThreadSafeAndCounted) {
  DebugMessages m;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&m, t] {
      for (int i = 0; i < 100; ++i)
        m.record({t % 2 ? VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT : VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT,
                  VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT, "id", "text"});
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(m.count(), 400u);
  EXPECT_EQ(m.error_count(), 200u);
  EXPECT_EQ(m.warning_count(), 200u);
  EXPECT_EQ(m.snapshot().size(), 400u);
  m.clear();
  EXPECT_EQ(m.count(), 0u);
}

/// A Context with the validation layer (and synchronization validation).
Result<std::unique_ptr<Context>> validated_context(bool synchronization) {
  ContextOptions opt;
  opt.validation = true;
  opt.synchronization_validation = synchronization;
  return Context::create(opt);
}

TEST(Context, DeviceFramesAndDeferredDestruction) {
  auto ctx = validated_context(true);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  auto dev = Device::create(**ctx);
  ASSERT_TRUE(dev.ok()) << dev.error().message;
  Device& d = **dev;
  {
    auto b = d.create_buffer({1024, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::readback, nullptr});
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_NE(b->mapped(), nullptr);
    EXPECT_EQ(d.live_objects(), 2);  // buffer + memory
    // Several empty frames: ticket numbers advance, waits return.
    for (int i = 0; i < 5; ++i) {
      auto cmd = d.begin_frame();
      ASSERT_TRUE(cmd.ok()) << cmd.error().message;
      vkCmdFillBuffer(*cmd, b->vk(), 0, VK_WHOLE_SIZE, 0x01020304u + static_cast<uint32_t>(i));
      auto ticket = d.end_frame();
      ASSERT_TRUE(ticket.ok()) << ticket.error().message;
      EXPECT_EQ(*ticket, static_cast<FrameTicket>(i + 1));
    }
    ASSERT_TRUE(d.wait(5).ok());
    b->invalidate();
    EXPECT_EQ(static_cast<const uint32_t*>(b->mapped())[0], 0x01020304u + 4u);
  }
  EXPECT_EQ(d.live_objects(), 0);  // retired (destroyed at the slot's next fence)
  EXPECT_FALSE(d.create_buffer({0, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}).ok());
  EXPECT_FALSE(d.create_image({0, 16}).ok());
  ASSERT_TRUE(d.wait_idle().ok());
  EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();
}

TEST(Context, MessengerRecordsValidationErrors) {
  // The zero-message checks of the frame tests mean something only if a real
  // mistake is caught: usage = 0 violates VUID-VkBufferCreateInfo-usage-requiredbitmask.
  auto ctx = validated_context(false);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  VkBufferCreateInfo bci{};
  bci.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bci.size = 16;
  bci.usage = 0;
  VkBuffer b = VK_NULL_HANDLE;
  if (vkCreateBuffer((*ctx)->device(), &bci, nullptr, &b) == VK_SUCCESS) vkDestroyBuffer((*ctx)->device(), b, nullptr);
  EXPECT_GE((*ctx)->debug_messages().error_count(), 1u);
  EXPECT_NE((*ctx)->debug_messages().to_string().find("usage"), std::string::npos)
      << (*ctx)->debug_messages().to_string();
}

TEST(Context, SynchronizationValidationIsActive) {
  // Two fills of one buffer without a barrier: a write-after-write hazard that
  // only synchronization validation reports.
  auto ctx = validated_context(true);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  {
    auto dev = Device::create(**ctx);
    ASSERT_TRUE(dev.ok()) << dev.error().message;
    auto b = (*dev)->create_buffer({256, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::readback, nullptr});
    ASSERT_TRUE(b.ok()) << b.error().message;
    auto cmd = (*dev)->begin_frame();
    ASSERT_TRUE(cmd.ok());
    vkCmdFillBuffer(*cmd, b->vk(), 0, VK_WHOLE_SIZE, 1u);
    vkCmdFillBuffer(*cmd, b->vk(), 0, VK_WHOLE_SIZE, 2u);
    ASSERT_TRUE((*dev)->end_frame().ok());
  }
  EXPECT_NE((*ctx)->debug_messages().to_string().find("SYNC-HAZARD-WRITE-AFTER-WRITE"), std::string::npos)
      << (*ctx)->debug_messages().to_string();
}

TEST(Context, EnvironmentTurnsValidationOn) {
  ::setenv("RTMESH_VALIDATION", "1", 1);
  auto ctx = Context::create();  // options say no validation
  ::unsetenv("RTMESH_VALIDATION");
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  EXPECT_TRUE((*ctx)->validation_enabled());
  EXPECT_TRUE((*ctx)->has_debug_messenger());
  EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();
}

TEST(Context, AdoptRejectsMissingHandles) {
  auto ctx = Context::adopt({});
  ASSERT_FALSE(ctx.ok());
  EXPECT_NE(ctx.error().message.find("adopt"), std::string::npos);
}

}  // namespace
}  // namespace rtm::engine
