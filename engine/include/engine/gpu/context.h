// engine/context.h — Vulkan instance, physical device, device and graphics queue.
//
// A Context is the one place that talks to the loader. It either creates
// everything itself (Context::create, vk-bootstrap style: an options struct with
// defaults, an error value instead of exceptions or exit()), or adopts handles a
// host engine already owns (Context::adopt, docs/DESIGN.md "Runtime and threading":
// the embedding case), in which case it never destroys them.
//
// Threads: create/adopt and destruction from one thread. debug_messages() may be
// read from any thread while the driver reports from any other.
#pragma once

#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rt_mesh/core/result.h"

namespace rtm::engine {

/// Messages the VK_EXT_debug_utils messenger received at WARNING or ERROR
/// severity, in arrival order: failures (the validation layer's warnings and
/// errors) apart from notes (the loader's information), see is_failure().
/// Thread-safe: the validation layer may call in from any thread.
class DebugMessages {
 public:
  struct Message {
    VkDebugUtilsMessageSeverityFlagBitsEXT severity;
    VkDebugUtilsMessageTypeFlagsEXT type;
    std::string id_name;  // e.g. "VUID-vkCmdDraw-None-02859" (may be empty)
    std::string text;
  };

  /// Whether `m` is a failure: a validation or performance message of the
  /// validation layer (warning or error), or any other error. The loader's own
  /// messages ("Loader Message", e.g. about VK_INSTANCE_LAYERS) are not.
  static bool is_failure(const Message& m);
  /// Keeps `m` as a failure (counted) or as a note (is_failure() false).
  void record(Message m);
  /// Counts of failures only (notes are not counted).
  std::size_t warning_count() const { return warnings_.load(); }
  std::size_t error_count() const { return errors_.load(); }
  /// Warnings plus errors.
  std::size_t count() const { return warning_count() + error_count(); }
  /// A copy of the failures recorded so far.
  std::vector<Message> snapshot() const;
  /// The messages that are not failures (loader information).
  std::vector<Message> notes() const;
  /// All messages, one per line, "[error] VUID-...: text" — for test failures.
  std::string to_string() const;
  void clear();

 private:
  mutable std::mutex mutex_;
  std::vector<Message> messages_;
  std::vector<Message> notes_;
  std::atomic<std::size_t> warnings_{0};
  std::atomic<std::size_t> errors_{0};
};

/// Options for Context::create. Defaults suit the headless lavapipe case.
struct ContextOptions {
  std::string application_name = "rtmesh";
  /// Requested instance/device API version; at least 1.1.
  uint32_t api_version = VK_API_VERSION_1_1;
  /// Enable VK_LAYER_KHRONOS_validation. Also turned on by the environment
  /// variable RTMESH_VALIDATION=1. If requested but not installed, create()
  /// fails (it is never silently dropped).
  bool validation = false;
  /// With validation: also enable the layer's synchronization validation
  /// (VK_EXT_validation_features), which reports missing barriers and hazards.
  bool synchronization_validation = false;
  /// Install a VK_EXT_debug_utils messenger recording warnings and errors.
  /// Always on when validation is on.
  bool debug_messenger = true;
  /// No surface, no presentation: offscreen rendering only. When headless and
  /// prefer_cpu_device, a CPU device (lavapipe) wins over discrete GPUs, so
  /// results are the same on every machine.
  bool headless = true;
  bool prefer_cpu_device = true;
  /// Enable fillModeNonSolid (wireframe) when the device supports it.
  bool want_fill_mode_non_solid = true;
  /// Extra instance / device extensions the caller needs (must be available).
  std::vector<std::string> instance_extensions;
  std::vector<std::string> device_extensions;
  /// Presentation (engine::Window, window.h): when set, only a queue family
  /// with graphics for which this returns true is used (a physical device
  /// without one is skipped), and VK_KHR_swapchain is enabled on the device.
  /// Called after the instance exists, e.g. with
  /// glfwGetPhysicalDevicePresentationSupport; Window::prepare_context_options
  /// fills it together with the instance extensions the surface needs. Empty
  /// (the default): no presentation, behaviour as before.
  std::function<bool(VkInstance, VkPhysicalDevice, uint32_t queue_family)> present_support;
};

/// Handles owned by a host engine, given to Context::adopt. The host keeps them
/// alive until the Context (and everything made from it) is destroyed, and
/// destroys them itself afterwards.
struct ExternalHandles {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;       // supports graphics and transfer
  uint32_t queue_family = 0;
  /// The API version the host created the instance/device with (>= 1.1).
  uint32_t api_version = VK_API_VERSION_1_1;
  /// Whether the host enabled the fillModeNonSolid feature on the device.
  bool fill_mode_non_solid_enabled = false;
  /// Install our own debug messenger on the host's instance. Requires that the
  /// host enabled VK_EXT_debug_utils on it; the messenger (not the instance)
  /// is destroyed with the Context.
  bool install_debug_messenger = false;
};

class Context {
 public:
  /// Creates instance, messenger, device and queue. Fails with a one-line
  /// reason (naming the VkResult where there is one).
  static Result<std::unique_ptr<Context>> create(const ContextOptions& options = {});
  /// Wraps a host's handles; validates them lightly (non-null, version, queue
  /// family supports graphics). Destroys nothing of the host's.
  static Result<std::unique_ptr<Context>> adopt(const ExternalHandles& handles);

  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_device_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  uint32_t api_version() const { return api_version_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_properties_; }
  /// fillModeNonSolid is enabled on the device (wireframe possible).
  bool fill_mode_non_solid() const { return fill_mode_non_solid_; }
  bool validation_enabled() const { return validation_; }
  bool owns_handles() const { return owns_; }
  /// The queue supports presentation and VK_KHR_swapchain is enabled
  /// (ContextOptions::present_support was set). False for adopted handles.
  bool presentation_enabled() const { return presentation_; }
  /// Empty (count() == 0) when no messenger is installed.
  const DebugMessages& debug_messages() const { return *messages_; }
  DebugMessages& debug_messages() { return *messages_; }
  bool has_debug_messenger() const { return messenger_ != VK_NULL_HANDLE; }

 private:
  Context();
  Status install_messenger();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  uint32_t api_version_ = VK_API_VERSION_1_1;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_properties_{};
  bool fill_mode_non_solid_ = false;
  bool validation_ = false;
  bool presentation_ = false;
  bool owns_ = true;
  // Heap-allocated so the messenger's user-data pointer never moves.
  std::unique_ptr<DebugMessages> messages_;
};

/// "VK_ERROR_OUT_OF_HOST_MEMORY" etc.
const char* vk_result_name(VkResult r);
/// Error{"what: VK_ERROR_..."}.
Error vk_error(const std::string& what, VkResult r);

}  // namespace rtm::engine
