// engine::Window (window.h). Headless — no DISPLAY / WAYLAND_DISPLAY, the
// normal case on the build machine — the tests check that available() is
// false with a reason, that every entry point fails with one clear line and
// never crashes, that an empty Window is inert, and the Context side of
// presentation (present_support predicate, VK_KHR_swapchain) on lavapipe with
// validation. With a display, Windowed.PresentsFrames opens a real window and
// presents frames with validation and synchronization validation on; it is
// skipped (not failed) where there is no display.
#include "engine/present/window.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "engine/gpu/device.h"
#include "engine/render/mesh.h"
#include "engine/render/renderer.h"
#include "engine/render/target.h"
#include "test_scene.h"

namespace rtm::engine {
namespace {

bool display_env() {
  for (const char* name : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(name);
    if (v && *v) return true;
  }
  return false;
}

TEST(Window, UnavailableWithoutDisplayFailsCleanly) {
  if (display_env()) GTEST_SKIP() << "a display is set; the headless behaviour is not observable here";
  EXPECT_FALSE(Window::available());
  const std::string reason = Window::unavailable_reason();
  EXPECT_NE(reason.find("DISPLAY"), std::string::npos) << reason;
  EXPECT_FALSE(Window::available());  // cached, same answer

  ContextOptions opt;
  const bool headless_before = opt.headless;
  const Status prepared = Window::prepare_context_options(opt);
  ASSERT_FALSE(prepared.ok());
  EXPECT_NE(prepared.error().message.find("no window available"), std::string::npos) << prepared.error().message;
  EXPECT_EQ(prepared.error().message.find('\n'), std::string::npos) << "one line";
  // Options untouched: the caller falls back to the headless path as is.
  EXPECT_TRUE(opt.instance_extensions.empty());
  EXPECT_FALSE(static_cast<bool>(opt.present_support));
  EXPECT_EQ(opt.headless, headless_before);

  // create() on an ordinary headless (validated) Context: a clear error, no
  // crash, no validation message.
  opt.validation = true;
  auto ctx = Context::create(opt);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  EXPECT_FALSE((*ctx)->presentation_enabled());
  auto win = Window::create(**ctx, {"test", 320, 240});
  ASSERT_FALSE(win.ok());
  const std::string msg = win.error().message;
  EXPECT_EQ(msg.rfind("Window::create: no window available", 0), 0u) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();
}

TEST(Window, EmptyWindowIsInert) {
  Window w;
  EXPECT_FALSE(static_cast<bool>(w));
  w.poll_events();
  EXPECT_TRUE(w.should_close());
  w.set_title("x");
  w.set_should_close(false);
  EXPECT_FALSE(w.key_down(Key::W));
  EXPECT_TRUE(w.take_key_presses().empty());
  EXPECT_EQ(w.take_mouse_drag(), glm::vec2(0.0f));
  EXPECT_EQ(w.extent().width, 0u);
  EXPECT_EQ(w.image_count(), 0u);
  EXPECT_TRUE(w.wait_idle().ok());
  OffscreenTarget none;
  auto p = w.present(none);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("Window::present"), std::string::npos) << p.error().message;
  Window moved = std::move(w);
  EXPECT_FALSE(static_cast<bool>(moved));
}

// The Context half of presentation, testable headless: a present_support
// predicate restricts the queue family and enables VK_KHR_swapchain
// (lavapipe has it); a predicate no family satisfies fails with one line.
TEST(Window, ContextPresentSupportPredicate) {
  ContextOptions opt;
  opt.validation = true;
  int calls = 0;
  opt.present_support = [&calls](VkInstance instance, VkPhysicalDevice pd, uint32_t) {
    ++calls;
    return instance != VK_NULL_HANDLE && pd != VK_NULL_HANDLE;
  };
  auto ctx = Context::create(opt);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  EXPECT_GT(calls, 0);
  EXPECT_TRUE((*ctx)->presentation_enabled());
  // Offscreen rendering is unchanged on a presentation-capable context.
  {
    auto dev = Device::create(**ctx);
    ASSERT_TRUE(dev.ok()) << dev.error().message;
    {
      auto ren = Renderer::create(**dev);
      ASSERT_TRUE(ren.ok()) << ren.error().message;
      auto target = (*ren)->create_target(64, 64);
      ASSERT_TRUE(target.ok()) << target.error().message;
      const test::Mesh m = test::icosphere(1);
      auto mesh = upload_mesh(**dev, m.vertices, m.indices);
      ASSERT_TRUE(mesh.ok()) << mesh.error().message;
      DrawParams p;
      p.view_proj = test::front_camera();
      ASSERT_TRUE((*ren)->draw_indexed(*target, *mesh, p).ok());
      auto img = (*ren)->read_back(*target);
      ASSERT_TRUE(img.ok()) << img.error().message;
      EXPECT_NE(img->pixel(32, 32), img->pixel(0, 0));  // the sphere covers the center
    }
    ASSERT_TRUE((*dev)->wait_idle().ok());
    EXPECT_EQ((*dev)->live_objects(), 0);
  }
  EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();

  ContextOptions none;
  none.present_support = [](VkInstance, VkPhysicalDevice, uint32_t) { return false; };
  auto failed = Context::create(none);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.error().message.find("can present"), std::string::npos) << failed.error().message;
  EXPECT_EQ(failed.error().message.find('\n'), std::string::npos);
}

// Only where a display exists (not on the headless build machine; run it
// with `xvfb-run -a build/bin/engine_test --gtest_filter='Window*'`): 60
// frames presented with validation and synchronization validation, a resize
// in the middle that the swapchain and the target follow.
TEST(Windowed, PresentsFrames) {
  if (!Window::available()) GTEST_SKIP() << "no window here: " << Window::unavailable_reason();
  ContextOptions opt;
  opt.validation = true;
  opt.synchronization_validation = true;
  ASSERT_TRUE(Window::prepare_context_options(opt).ok());
  auto ctx = Context::create(opt);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  {
    auto win = Window::create(**ctx, {"rtmesh window_test", 320, 240});
    ASSERT_TRUE(win.ok()) << win.error().message;
    EXPECT_GE(win->image_count(), 1u);
    auto dev = Device::create(**ctx);
    ASSERT_TRUE(dev.ok()) << dev.error().message;
    {
      auto ren = Renderer::create(**dev);
      ASSERT_TRUE(ren.ok()) << ren.error().message;
      const test::Mesh m = test::icosphere(2);
      auto mesh = upload_mesh(**dev, m.vertices, m.indices);
      ASSERT_TRUE(mesh.ok()) << mesh.error().message;
      VkExtent2D ext = win->extent();
      auto target = (*ren)->create_target(std::max(ext.width, 1u), std::max(ext.height, 1u));
      ASSERT_TRUE(target.ok()) << target.error().message;
      int presented = 0;
      const uint64_t generation = win->swapchain_generation();
      for (int i = 0; i < 60; ++i) {
        if (i == 20) win->set_size(200, 150);  // the swapchain must follow
        win->poll_events();
        if (win->extent().width && (win->extent().width != target->width() ||
                                    win->extent().height != target->height())) {
          ASSERT_TRUE(win->wait_idle().ok());
          auto t = (*ren)->create_target(win->extent().width, win->extent().height);
          ASSERT_TRUE(t.ok()) << t.error().message;
          *target = std::move(t).value();
        }
        DrawParams p;
        p.view_proj = test::front_camera(float(target->width()) / float(target->height()));
        ASSERT_TRUE((*ren)->draw_indexed(*target, *mesh, p).ok());
        auto r = win->present(*target);
        ASSERT_TRUE(r.ok()) << r.error().message;
        presented += r->presented ? 1 : 0;
      }
      EXPECT_GT(presented, 30);
      EXPECT_GT(win->swapchain_generation(), generation) << "not recreated after the resize";
      EXPECT_EQ(win->extent().width, 200u);
      EXPECT_EQ(win->extent().height, 150u);
      EXPECT_EQ(target->width(), 200u);
      ASSERT_TRUE(win->wait_idle().ok());
    }
    ASSERT_TRUE((*dev)->wait_idle().ok());
    EXPECT_EQ((*dev)->live_objects(), 0);
  }
  EXPECT_EQ((*ctx)->debug_messages().count(), 0u) << (*ctx)->debug_messages().to_string();
}

}  // namespace
}  // namespace rtm::engine
