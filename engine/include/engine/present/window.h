// engine/window.h — a GLFW window, its VkSurfaceKHR and swapchain, and the
// copy of an offscreen frame into the swapchain image (docs/DESIGN.md "Data flow":
// "GLFW window when a display exists").
//
// The Renderer keeps rendering into an OffscreenTarget (target.h) exactly as
// headless; present() then acquires a swapchain image, blits the target's
// color into it and presents it:
//
//   render thread, per frame
//     Renderer::draw / draw_instances(target)   Device frame n: render pass, the
//                                               color ends in TRANSFER_SRC_OPTIMAL
//     Window::present(target)                   wait this slot's fence; acquire
//                                               (signals acquire[slot]); one
//                                               submission on the same queue: wait
//                                               acquire[slot] at TRANSFER, barrier
//                                               (color writes -> transfer read;
//                                               image UNDEFINED -> TRANSFER_DST),
//                                               blit, barrier -> PRESENT_SRC,
//                                               signal present[image], fence[slot];
//                                               vkQueuePresentKHR waits present[image]
//
// The copy is submitted after the Device's frame on the one queue, so the
// pipeline barrier orders it after that frame's color writes, and the next
// frame's render pass (its external dependency has TRANSFER in its source
// stages) waits for the copy before clearing the target again. Acquire
// semaphores and fences are per frame in flight (kFramesInFlight); the present
// semaphores are per swapchain image (a semaphore a present waits on may only
// be signalled again once that image was re-acquired). On a resize callback,
// VK_ERROR_OUT_OF_DATE_KHR or VK_SUBOPTIMAL_KHR the swapchain is recreated
// (after vkDeviceWaitIdle, passing the old one as oldSwapchain); a minimized
// window (zero extent) presents nothing until it is restored.
//
// Use:
//   if (Window::available()) {
//     ContextOptions o;  Window::prepare_context_options(o);   // extensions, present queue
//     auto ctx = Context::create(o);  auto win = Window::create(**ctx, {...});
//     ... loop: win->poll_events(); if (win->should_close()) break;
//         if (win->extent() != target extent) { win->wait_idle(); recreate target; }
//         draw into target; win->present(target);
//   } else { headless, lavapipe offscreen, unchanged }
//
// available() is false without DISPLAY / WAYLAND_DISPLAY, when glfwInit fails,
// when the Vulkan loader has no surface extensions (glfwVulkanSupported), and
// when the engine was built without GLFW (RTMESH_HAVE_GLFW undefined).
//
// Threads: everything from the main thread (GLFW's rule), which must also be
// the render thread that runs the Device's frames. The Context must outlive
// the Window.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/context.h"
#include "engine/render/target.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

struct WindowOptions {
  std::string title = "rtmesh";
  uint32_t width = 1280;  // window size in screen coordinates (> 0)
  uint32_t height = 720;
  bool resizable = true;
  /// FIFO (always available) when true; otherwise MAILBOX, then IMMEDIATE, then FIFO.
  bool vsync = true;
};

/// Keys the samples use (mapped to GLFW key codes inside window.cpp, so users
/// need no GLFW header).
enum class Key {
  W, A, S, D, Q, E, R, F, P, Space, LeftShift, Escape,
  Up, Down, Left, Right, LeftBracket, RightBracket, Comma, Period, M,
};

struct PresentResult {
  bool presented = false;  ///< an image was presented (false: minimized or out of date)
  bool recreated = false;  ///< the swapchain was recreated during this call
  uint32_t image = 0;      ///< the swapchain image index presented
};

class Window {
 public:
  /// Whether a window can be opened here (see the header comment). Cheap
  /// after the first call; never crashes without a display.
  static bool available();
  /// Why available() is false ("" when it is true).
  static std::string unavailable_reason();
  /// Adds to `options` what presentation needs: the instance extensions
  /// glfwGetRequiredInstanceExtensions names, a present_support predicate
  /// (glfwGetPhysicalDevicePresentationSupport) that selects a graphics queue
  /// able to present (VK_KHR_swapchain is then enabled by Context), and
  /// headless = false. Fails (unchanged options) when !available().
  static Status prepare_context_options(ContextOptions& options);

  /// Opens the window, creates its surface and swapchain. Fails with one line
  /// when !available(), when the Context has no presentation
  /// (prepare_context_options was not used), or when the Context's queue
  /// cannot present to this surface.
  static Result<Window> create(Context& context, const WindowOptions& options = {});

  Window();
  ~Window();
  Window(Window&&) noexcept;
  Window& operator=(Window&&) noexcept;
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  explicit operator bool() const { return static_cast<bool>(impl_); }

  // ---- events and input
  void poll_events();
  bool should_close() const;
  void set_should_close(bool close);
  void set_title(const std::string& title);
  /// Asks the window system for this size (screen coordinates); the
  /// swapchain follows at a later poll_events()/present().
  void set_size(uint32_t width, uint32_t height);
  bool key_down(Key key) const;
  /// Keys pressed (and auto-repeated) since the last call, in order.
  std::vector<Key> take_key_presses();
  /// Cursor movement in pixels since the last call while the left mouse
  /// button was held (0 otherwise).
  glm::vec2 take_mouse_drag();

  // ---- presentation (render thread = main thread, outside a Device frame)
  /// The swapchain extent: the size to render the offscreen target at
  /// ({0, 0} while minimized). May change in poll_events()/present().
  VkExtent2D extent() const;
  VkFormat swapchain_format() const;
  uint32_t image_count() const;
  uint64_t swapchain_generation() const;  ///< increments on every (re)creation
  /// Copies the color of `target` (a frame of the Renderer was submitted into
  /// it: target.last_frame() != 0, color in TRANSFER_SRC_OPTIMAL) into the
  /// next swapchain image, scaled when the extents differ, and presents it.
  /// Precondition: `target` stays alive until wait_idle() (or two more
  /// present() calls): the Device's deletion lists do not cover this copy.
  Result<PresentResult> present(const OffscreenTarget& target);
  /// Waits until the GPU is idle (every copy done); call before replacing the
  /// target that present() read.
  Status wait_idle();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rtm::engine
