// Window: GLFW window, surface, swapchain, the blit of the offscreen target
// into the acquired image, presentation and recreation (window.h).
#include "engine/present/window.h"

#include "engine/gpu/barriers.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <utility>

#ifdef RTMESH_HAVE_GLFW
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#endif

namespace rtm::engine {

#ifndef RTMESH_HAVE_GLFW
// ---------------------------------------------------------------- no GLFW

struct Window::Impl {};

bool Window::available() { return false; }
std::string Window::unavailable_reason() { return "the engine was built without GLFW (libglfw3-dev)"; }
Status Window::prepare_context_options(ContextOptions&) {
  return make_error("Window: no window available: " + unavailable_reason());
}
Result<Window> Window::create(Context&, const WindowOptions&) {
  return make_error("Window::create: no window available: " + unavailable_reason());
}
void Window::poll_events() {}
bool Window::should_close() const { return true; }
void Window::set_should_close(bool) {}
void Window::set_title(const std::string&) {}
void Window::set_size(uint32_t, uint32_t) {}
bool Window::key_down(Key) const { return false; }
std::vector<Key> Window::take_key_presses() { return {}; }
glm::vec2 Window::take_mouse_drag() { return glm::vec2(0.0f); }
VkExtent2D Window::extent() const { return {0, 0}; }
VkFormat Window::swapchain_format() const { return VK_FORMAT_UNDEFINED; }
uint32_t Window::image_count() const { return 0; }
uint64_t Window::swapchain_generation() const { return 0; }
Result<PresentResult> Window::present(const OffscreenTarget&) { return make_error("Window::present: no window"); }
Status Window::wait_idle() { return {}; }

#else
// ---------------------------------------------------------------- GLFW

namespace {

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

std::mutex g_mutex;          // guards everything below (GLFW itself: main thread only)
int g_refs = 0;              // live users of glfwInit (windows, probes)
std::string g_last_error;    // from the GLFW error callback
std::optional<bool> g_available;
std::string g_reason;

void glfw_error(int code, const char* text) {
  g_last_error = "GLFW error " + std::to_string(code) + ": " + (text ? text : "");
}

// Takes a reference on the GLFW library, initializing it on the first one.
Status glfw_acquire() {
  std::lock_guard lock(g_mutex);
  if (g_refs == 0) {
    glfwSetErrorCallback(glfw_error);
    g_last_error.clear();
    if (glfwInit() != GLFW_TRUE)
      return make_error("glfwInit failed" + (g_last_error.empty() ? std::string() : " (" + g_last_error + ")"));
  }
  ++g_refs;
  return {};
}

void glfw_release() {
  std::lock_guard lock(g_mutex);
  if (g_refs > 0 && --g_refs == 0) glfwTerminate();
}

int glfw_key(Key k) {
  switch (k) {
    case Key::W: return GLFW_KEY_W;
    case Key::A: return GLFW_KEY_A;
    case Key::S: return GLFW_KEY_S;
    case Key::D: return GLFW_KEY_D;
    case Key::Q: return GLFW_KEY_Q;
    case Key::E: return GLFW_KEY_E;
    case Key::R: return GLFW_KEY_R;
    case Key::F: return GLFW_KEY_F;
    case Key::P: return GLFW_KEY_P;
    case Key::Space: return GLFW_KEY_SPACE;
    case Key::LeftShift: return GLFW_KEY_LEFT_SHIFT;
    case Key::Escape: return GLFW_KEY_ESCAPE;
    case Key::Up: return GLFW_KEY_UP;
    case Key::Down: return GLFW_KEY_DOWN;
    case Key::Left: return GLFW_KEY_LEFT;
    case Key::Right: return GLFW_KEY_RIGHT;
    case Key::LeftBracket: return GLFW_KEY_LEFT_BRACKET;
    case Key::RightBracket: return GLFW_KEY_RIGHT_BRACKET;
    case Key::Comma: return GLFW_KEY_COMMA;
    case Key::Period: return GLFW_KEY_PERIOD;
    case Key::M: return GLFW_KEY_M;
  }
  return GLFW_KEY_UNKNOWN;
}

std::optional<Key> from_glfw_key(int key) {
  for (int i = 0; i <= static_cast<int>(Key::M); ++i)
    if (glfw_key(static_cast<Key>(i)) == key) return static_cast<Key>(i);
  return std::nullopt;
}

}  // namespace

struct Window::Impl {
  Context* context = nullptr;
  WindowOptions options;
  GLFWwindow* window = nullptr;
  bool glfw_ref = false;
  VkSurfaceKHR surface = VK_NULL_HANDLE;

  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{0, 0};
  bool blit = true;  // vkCmdBlitImage (formats support it) or vkCmdCopyImage (same format and extent)
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkSemaphore> present_done;  // per swapchain image
  uint64_t generation = 0;
  bool needs_recreate = false;  // resize callback, SUBOPTIMAL, OUT_OF_DATE

  struct Frame {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;       // created signalled; always submitted after a reset
    VkSemaphore acquired = VK_NULL_HANDLE;
  };
  VkCommandPool pool = VK_NULL_HANDLE;
  Frame frames[kFramesInFlight]{};
  uint64_t frame = 0;

  std::vector<Key> presses;
  glm::dvec2 last_cursor{0.0};
  bool cursor_valid = false;
  glm::vec2 drag{0.0f};

  VkDevice dev() const { return context->device(); }

  ~Impl() {
    if (context && context->device()) vkDeviceWaitIdle(dev());
    destroy_swapchain_objects();
    if (swapchain) vkDestroySwapchainKHR(dev(), swapchain, nullptr);
    for (Frame& f : frames) {
      if (f.fence) vkDestroyFence(dev(), f.fence, nullptr);
      if (f.acquired) vkDestroySemaphore(dev(), f.acquired, nullptr);
    }
    if (pool) vkDestroyCommandPool(dev(), pool, nullptr);
    if (surface) vkDestroySurfaceKHR(context->instance(), surface, nullptr);
    if (window) glfwDestroyWindow(window);
    if (glfw_ref) glfw_release();
  }

  void destroy_swapchain_objects() {
    for (VkImageView v : views) vkDestroyImageView(dev(), v, nullptr);
    for (VkSemaphore s : present_done) vkDestroySemaphore(dev(), s, nullptr);
    views.clear();
    present_done.clear();
    images.clear();
  }

  Status create_sync() {
    VkCommandPoolCreateInfo pci{};
    pci.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT | VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pci.queueFamilyIndex = context->queue_family();
    if (VkResult r = vkCreateCommandPool(dev(), &pci, nullptr, &pool); r != VK_SUCCESS)
      return vk_error("Window: vkCreateCommandPool", r);
    for (Frame& f : frames) {
      VkCommandBufferAllocateInfo ai{};
      ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
      ai.commandPool = pool;
      ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      ai.commandBufferCount = 1;
      if (VkResult r = vkAllocateCommandBuffers(dev(), &ai, &f.cmd); r != VK_SUCCESS)
        return vk_error("Window: vkAllocateCommandBuffers", r);
      VkFenceCreateInfo fci{};
      fci.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
      fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
      if (VkResult r = vkCreateFence(dev(), &fci, nullptr, &f.fence); r != VK_SUCCESS)
        return vk_error("Window: vkCreateFence", r);
      VkSemaphoreCreateInfo sci{};
      sci.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
      if (VkResult r = vkCreateSemaphore(dev(), &sci, nullptr, &f.acquired); r != VK_SUCCESS)
        return vk_error("Window: vkCreateSemaphore", r);
    }
    return {};
  }

  // (Re)creates the swapchain for the surface's current extent. Zero extent
  // (minimized): no swapchain, extent {0, 0}, success.
  Status recreate() {
    VkPhysicalDevice pd = context->physical_device();
    if (VkResult r = vkDeviceWaitIdle(dev()); r != VK_SUCCESS) return vk_error("Window: vkDeviceWaitIdle", r);
    VkSurfaceCapabilitiesKHR caps{};
    if (VkResult r = vkGetPhysicalDeviceSurfaceCapabilitiesKHR(pd, surface, &caps); r != VK_SUCCESS)
      return vk_error("Window: vkGetPhysicalDeviceSurfaceCapabilitiesKHR", r);
    VkExtent2D want = caps.currentExtent;
    if (want.width == UINT32_MAX) {
      int w = 0, h = 0;
      glfwGetFramebufferSize(window, &w, &h);
      want.width = std::clamp(static_cast<uint32_t>(std::max(w, 0)), caps.minImageExtent.width, caps.maxImageExtent.width);
      want.height =
          std::clamp(static_cast<uint32_t>(std::max(h, 0)), caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    destroy_swapchain_objects();
    needs_recreate = false;
    if (want.width == 0 || want.height == 0) {
      if (swapchain) vkDestroySwapchainKHR(dev(), std::exchange(swapchain, VK_NULL_HANDLE), nullptr);
      extent = {0, 0};
      return {};
    }
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
      return make_error("Window: the surface's swapchain images cannot be a transfer destination");

    uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, formats.data());
    if (formats.empty()) return make_error("Window: the surface reports no formats");
    // The target is UNORM with the shader's output as is (the PNGs show the
    // same bytes), so a UNORM swapchain shows what the headless path writes.
    VkSurfaceFormatKHR chosen = formats[0];
    for (VkFormat f : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM}) {
      auto it = std::find_if(formats.begin(), formats.end(), [&](const VkSurfaceFormatKHR& s) {
        return s.format == f && s.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
      });
      if (it != formats.end()) {
        chosen = *it;
        break;
      }
    }
    VkFormatProperties src_props{}, dst_props{};
    vkGetPhysicalDeviceFormatProperties(pd, kColorFormat, &src_props);
    vkGetPhysicalDeviceFormatProperties(pd, chosen.format, &dst_props);
    blit = (src_props.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT) &&
           (dst_props.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT);
    if (!blit && chosen.format != kColorFormat)
      return make_error("Window: swapchain format " + std::to_string(chosen.format) +
                        " supports neither a blit nor a copy from the R8G8B8A8_UNORM target");

    n = 0;
    vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, nullptr);
    std::vector<VkPresentModeKHR> modes(n);
    vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, modes.data());
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
    if (!options.vsync)
      for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
        if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
          mode = m;
          break;
        }

    uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount > 0) count = std::min(count, caps.maxImageCount);
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & alpha))
      for (VkCompositeAlphaFlagBitsKHR a : {VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR, VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR,
                                            VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
        if (caps.supportedCompositeAlpha & a) {
          alpha = a;
          break;
        }

    VkSwapchainCreateInfoKHR sci{};
    sci.sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR;
    sci.surface = surface;
    sci.minImageCount = count;
    sci.imageFormat = chosen.format;
    sci.imageColorSpace = chosen.colorSpace;
    sci.imageExtent = want;
    sci.imageArrayLayers = 1;
    sci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                     (caps.supportedUsageFlags & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
    sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    sci.preTransform = caps.currentTransform;
    sci.compositeAlpha = alpha;
    sci.presentMode = mode;
    sci.clipped = VK_TRUE;
    sci.oldSwapchain = swapchain;
    VkSwapchainKHR created = VK_NULL_HANDLE;
    const VkResult r = vkCreateSwapchainKHR(dev(), &sci, nullptr, &created);
    if (swapchain) vkDestroySwapchainKHR(dev(), std::exchange(swapchain, VK_NULL_HANDLE), nullptr);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {  // resized again meanwhile: retry at the next present()
      extent = {0, 0};
      needs_recreate = true;
      return {};
    }
    if (r != VK_SUCCESS) return vk_error("Window: vkCreateSwapchainKHR", r);
    swapchain = created;
    format = chosen.format;
    extent = want;
    ++generation;

    n = 0;
    vkGetSwapchainImagesKHR(dev(), swapchain, &n, nullptr);
    images.resize(n);
    vkGetSwapchainImagesKHR(dev(), swapchain, &n, images.data());
    for (VkImage img : images) {
      VkImageViewCreateInfo vci{};
      vci.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
      vci.image = img;
      vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
      vci.format = format;
      vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      VkImageView view = VK_NULL_HANDLE;
      if (VkResult rv = vkCreateImageView(dev(), &vci, nullptr, &view); rv != VK_SUCCESS)
        return vk_error("Window: vkCreateImageView (swapchain)", rv);
      views.push_back(view);
      VkSemaphoreCreateInfo semi{};
      semi.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
      VkSemaphore sem = VK_NULL_HANDLE;
      if (VkResult rs = vkCreateSemaphore(dev(), &semi, nullptr, &sem); rs != VK_SUCCESS)
        return vk_error("Window: vkCreateSemaphore", rs);
      present_done.push_back(sem);
    }
    return {};
  }

  void record_copy(VkCommandBuffer cmd, const OffscreenTarget& target, VkImage dst) const {
    // The Device's frame wrote the target's color (its render pass left it in
    // TRANSFER_SRC_OPTIMAL): make those writes visible to the transfer read.
    const VkImageMemoryBarrier b[2] = {
        image_barrier(target.color().vk(), VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL),
        // The acquired image: its old contents are not needed. The source stage
        // (TRANSFER) is the stage the acquire semaphore is waited at, so the
        // transition happens after the presentation engine released the image.
        image_barrier(dst, 0, VK_ACCESS_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL)};
    pipeline_barrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, {}, b);
    if (blit) {
      VkImageBlit region{};
      region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.srcOffsets[1] = {static_cast<int32_t>(target.width()), static_cast<int32_t>(target.height()), 1};
      region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.dstOffsets[1] = {static_cast<int32_t>(extent.width), static_cast<int32_t>(extent.height), 1};
      vkCmdBlitImage(cmd, target.color().vk(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region, VK_FILTER_NEAREST);
    } else {
      VkImageCopy region{};
      region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.extent = {std::min(target.width(), extent.width), std::min(target.height(), extent.height), 1};
      vkCmdCopyImage(cmd, target.color().vk(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    }
    // The present's semaphore wait makes the writes available (dst access 0).
    pipeline_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT,
                     image_barrier(dst, VK_ACCESS_TRANSFER_WRITE_BIT, 0, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                   VK_IMAGE_LAYOUT_PRESENT_SRC_KHR));
  }
};

bool Window::available() {
  {
    std::lock_guard lock(g_mutex);
    if (g_available) return *g_available;
  }
  bool ok = false;
  std::string reason;
  if (!env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY")) {
    reason = "no display (neither DISPLAY nor WAYLAND_DISPLAY is set)";
  } else if (Status s = glfw_acquire(); !s) {
    reason = s.error().message;
  } else {
    if (glfwVulkanSupported() != GLFW_TRUE)
      reason = "GLFW finds no Vulkan loader with surface extensions (glfwVulkanSupported)";
    else
      ok = true;
    glfw_release();
  }
  std::lock_guard lock(g_mutex);
  g_available = ok;
  g_reason = reason;
  return ok;
}

std::string Window::unavailable_reason() {
  (void)available();
  std::lock_guard lock(g_mutex);
  return g_reason;
}

Status Window::prepare_context_options(ContextOptions& options) {
  if (!available()) return make_error("Window: no window available: " + unavailable_reason());
  if (Status s = glfw_acquire(); !s) return s;
  uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  std::vector<std::string> exts;
  for (uint32_t i = 0; names && i < n; ++i) exts.emplace_back(names[i]);
  glfw_release();
  if (exts.empty()) return make_error("Window: glfwGetRequiredInstanceExtensions names no extensions");
  for (const std::string& e : exts)
    if (std::find(options.instance_extensions.begin(), options.instance_extensions.end(), e) ==
        options.instance_extensions.end())
      options.instance_extensions.push_back(e);
  options.headless = false;
  // GLFW stays initialized while Context::create calls this: the caller keeps
  // it alive through the window it opens next; the predicate initializes it
  // itself if needed.
  options.present_support = [](VkInstance instance, VkPhysicalDevice pd, uint32_t family) {
    if (!glfw_acquire()) return false;
    const bool ok = glfwGetPhysicalDevicePresentationSupport(instance, pd, family) == GLFW_TRUE;
    glfw_release();
    return ok;
  };
  return {};
}

Result<Window> Window::create(Context& context, const WindowOptions& options) {
  if (!available()) return make_error("Window::create: no window available: " + unavailable_reason());
  if (!context.presentation_enabled())
    return make_error(
        "Window::create: the Context was created without presentation (use Window::prepare_context_options)");
  if (options.width == 0 || options.height == 0) return make_error("Window::create: width and height must be > 0");
  Window w;
  w.impl_ = std::make_unique<Impl>();
  Impl& im = *w.impl_;
  im.context = &context;
  im.options = options;
  if (Status s = glfw_acquire(); !s) return make_error("Window::create: " + s.error().message);
  im.glfw_ref = true;
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, options.resizable ? GLFW_TRUE : GLFW_FALSE);
  g_last_error.clear();
  im.window = glfwCreateWindow(static_cast<int>(options.width), static_cast<int>(options.height),
                               options.title.c_str(), nullptr, nullptr);
  if (!im.window)
    return make_error("Window::create: glfwCreateWindow failed" +
                      (g_last_error.empty() ? std::string() : " (" + g_last_error + ")"));
  glfwSetWindowUserPointer(im.window, &im);
  glfwSetFramebufferSizeCallback(im.window, [](GLFWwindow* win, int, int) {
    static_cast<Impl*>(glfwGetWindowUserPointer(win))->needs_recreate = true;
  });
  glfwSetKeyCallback(im.window, [](GLFWwindow* win, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    if (auto k = from_glfw_key(key)) static_cast<Impl*>(glfwGetWindowUserPointer(win))->presses.push_back(*k);
  });
  if (VkResult r = glfwCreateWindowSurface(context.instance(), im.window, nullptr, &im.surface); r != VK_SUCCESS)
    return vk_error("Window::create: glfwCreateWindowSurface", r);
  VkBool32 supported = VK_FALSE;
  if (VkResult r = vkGetPhysicalDeviceSurfaceSupportKHR(context.physical_device(), context.queue_family(), im.surface,
                                                        &supported);
      r != VK_SUCCESS)
    return vk_error("Window::create: vkGetPhysicalDeviceSurfaceSupportKHR", r);
  if (!supported)
    return make_error("Window::create: queue family " + std::to_string(context.queue_family()) + " of " +
                      context.properties().deviceName + " cannot present to the window's surface");
  if (Status s = im.create_sync(); !s) return s.error();
  if (Status s = im.recreate(); !s) return s.error();
  return w;
}

Window::Window() = default;
Window::~Window() = default;
Window::Window(Window&&) noexcept = default;
Window& Window::operator=(Window&&) noexcept = default;

void Window::poll_events() {
  if (!impl_) return;
  glfwPollEvents();
  double x = 0, y = 0;
  glfwGetCursorPos(impl_->window, &x, &y);
  const bool held = glfwGetMouseButton(impl_->window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  if (held && impl_->cursor_valid) impl_->drag += glm::vec2(glm::dvec2(x, y) - impl_->last_cursor);
  impl_->last_cursor = {x, y};
  impl_->cursor_valid = held;
}

bool Window::should_close() const { return !impl_ || glfwWindowShouldClose(impl_->window) == GLFW_TRUE; }
void Window::set_should_close(bool close) {
  if (impl_) glfwSetWindowShouldClose(impl_->window, close ? GLFW_TRUE : GLFW_FALSE);
}
void Window::set_title(const std::string& title) {
  if (impl_) glfwSetWindowTitle(impl_->window, title.c_str());
}
void Window::set_size(uint32_t width, uint32_t height) {
  if (impl_ && width > 0 && height > 0)
    glfwSetWindowSize(impl_->window, static_cast<int>(width), static_cast<int>(height));
}
bool Window::key_down(Key key) const {
  return impl_ && glfwGetKey(impl_->window, glfw_key(key)) == GLFW_PRESS;
}
std::vector<Key> Window::take_key_presses() {
  if (!impl_) return {};
  return std::exchange(impl_->presses, {});
}
glm::vec2 Window::take_mouse_drag() {
  if (!impl_) return glm::vec2(0.0f);
  return std::exchange(impl_->drag, glm::vec2(0.0f));
}

VkExtent2D Window::extent() const { return impl_ ? impl_->extent : VkExtent2D{0, 0}; }
VkFormat Window::swapchain_format() const { return impl_ ? impl_->format : VK_FORMAT_UNDEFINED; }
uint32_t Window::image_count() const { return impl_ ? static_cast<uint32_t>(impl_->images.size()) : 0u; }
uint64_t Window::swapchain_generation() const { return impl_ ? impl_->generation : 0u; }

Status Window::wait_idle() {
  if (!impl_) return {};
  if (VkResult r = vkDeviceWaitIdle(impl_->dev()); r != VK_SUCCESS) return vk_error("Window: vkDeviceWaitIdle", r);
  return {};
}

Result<PresentResult> Window::present(const OffscreenTarget& target) {
  if (!impl_) return make_error("Window::present: empty Window");
  if (target.last_frame() == 0) return make_error("Window::present: nothing was rendered into the target");
  Impl& im = *impl_;
  PresentResult out;
  if (im.needs_recreate || !im.swapchain) {
    if (Status s = im.recreate(); !s) return s.error();
    out.recreated = true;
    if (!im.swapchain) return out;  // minimized
  }
  Impl::Frame& f = im.frames[im.frame % kFramesInFlight];
  if (VkResult r = vkWaitForFences(im.dev(), 1, &f.fence, VK_TRUE, UINT64_MAX); r != VK_SUCCESS)
    return vk_error("Window::present: vkWaitForFences", r);

  uint32_t index = 0;
  VkResult acq = vkAcquireNextImageKHR(im.dev(), im.swapchain, UINT64_MAX, f.acquired, VK_NULL_HANDLE, &index);
  if (acq == VK_ERROR_OUT_OF_DATE_KHR) {
    // Nothing was signalled: recreate and present the next frame.
    if (Status s = im.recreate(); !s) return s.error();
    out.recreated = true;
    return out;
  }
  if (acq == VK_SUBOPTIMAL_KHR) im.needs_recreate = true;  // still usable: present it, then recreate
  else if (acq != VK_SUCCESS) return vk_error("Window::present: vkAcquireNextImageKHR", acq);

  VkCommandBuffer cmd = f.cmd;
  if (VkResult r = vkResetCommandBuffer(cmd, 0); r != VK_SUCCESS) return vk_error("Window: vkResetCommandBuffer", r);
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  if (VkResult r = vkBeginCommandBuffer(cmd, &bi); r != VK_SUCCESS) return vk_error("Window: vkBeginCommandBuffer", r);
  im.record_copy(cmd, target, im.images[index]);
  if (VkResult r = vkEndCommandBuffer(cmd); r != VK_SUCCESS) return vk_error("Window: vkEndCommandBuffer", r);

  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &f.acquired;
  si.pWaitDstStageMask = &wait_stage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &im.present_done[index];
  // Reset only now: every path above that returns leaves the fence signalled.
  if (VkResult r = vkResetFences(im.dev(), 1, &f.fence); r != VK_SUCCESS) return vk_error("Window: vkResetFences", r);
  if (VkResult r = vkQueueSubmit(im.context->queue(), 1, &si, f.fence); r != VK_SUCCESS)
    return vk_error("Window::present: vkQueueSubmit", r);
  ++im.frame;

  VkPresentInfoKHR pi{};
  pi.sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR;
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &im.present_done[index];
  pi.swapchainCount = 1;
  pi.pSwapchains = &im.swapchain;
  pi.pImageIndices = &index;
  const VkResult pr = vkQueuePresentKHR(im.context->queue(), &pi);
  out.image = index;
  if (pr == VK_SUCCESS || pr == VK_SUBOPTIMAL_KHR) out.presented = true;
  if (pr == VK_ERROR_OUT_OF_DATE_KHR || pr == VK_SUBOPTIMAL_KHR) im.needs_recreate = true;
  else if (pr != VK_SUCCESS) return vk_error("Window::present: vkQueuePresentKHR", pr);
  if (im.needs_recreate) {
    if (Status s = im.recreate(); !s) return s.error();
    out.recreated = true;
  }
  return out;
}

#endif  // RTMESH_HAVE_GLFW

}  // namespace rtm::engine
