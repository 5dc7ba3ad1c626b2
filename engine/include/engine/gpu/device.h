// engine/device.h — the Device: creates every GPU object, owns the frames in
// flight and their deletion lists.
//
// Frames (STYLE.md practice 4): kFramesInFlight PerFrame slots, each with a
// command pool and buffer, a fence and a deletion list. begin_frame() moves to
// the next slot, waits for that slot's previous submission, then destroys what
// was retired while that slot was current, and opens its command buffer;
// end_frame() submits it with the slot's fence. An object retired while frame n
// is current (or between end_frame(n) and begin_frame(n+1)) is destroyed at
// begin_frame(n + kFramesInFlight), after the fences of frames n-1 and n were
// both waited for, so nothing in flight can still read it. The same path
// retires the old index buffer when the renderer swaps in a rebuilt one.
//
// Threads: frame calls (begin_frame/end_frame/wait) from the render thread
// only. destroy_later() and handle destruction may come from any thread.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/gpu/context.h"
#include "engine/gpu/handle.h"
#include "engine/gpu/image.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

inline constexpr uint32_t kFramesInFlight = 2;

/// Identifies one submitted frame (its frame number, >= 1); 0 = none.
using FrameTicket = uint64_t;

class Device {
 public:
  /// The Context must outlive the Device.
  static Result<std::unique_ptr<Device>> create(Context& context);
  /// Waits for every frame in flight, then destroys everything retired.
  /// Precondition: every Buffer/Image/Unique made by this Device is gone.
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  // ---- objects
  Result<Buffer> create_buffer(const BufferCreateInfo& info);
  Result<Image> create_image(const ImageCreateInfo& info);
  /// Takes ownership of a raw handle (made with this device) so it is retired
  /// through the frame mechanism.
  template <class T>
  Unique<T> own(T handle) {
    if (handle != T{}) note_created();
    return Unique<T>(this, handle);
  }

  // ---- frames (render thread)
  /// Starts frame n+1: waits for the slot's previous submission, runs its
  /// deletion list, resets its command pool and begins its command buffer.
  Result<VkCommandBuffer> begin_frame();
  /// Ends and submits the current command buffer; returns its ticket.
  Result<FrameTicket> end_frame();
  /// Blocks until the frame with this ticket has completed on the GPU.
  Status wait(FrameTicket ticket);
  /// Non-blocking: true when the frame with this ticket has completed (its
  /// fence signalled, or its slot was reused, which waited for it). 0 = no
  /// frame: true. A ticket not yet submitted: false. Fences signal in
  /// submission order on the one queue, so every earlier frame is done too.
  bool is_complete(FrameTicket ticket);
  /// Waits for every frame in flight and destroys every retired object.
  Status wait_idle();
  bool in_frame() const { return recording_; }
  /// The number of the current (last begun) frame; 0 before the first.
  uint64_t frame_number() const { return frame_number_; }

  // ---- deferred destruction (any thread)
  void destroy_later(VkBuffer h);
  void destroy_later(VkImage h);
  void destroy_later(VkImageView h);
  void destroy_later(VkDeviceMemory h);
  void destroy_later(VkFramebuffer h);
  void destroy_later(VkRenderPass h);
  void destroy_later(VkPipeline h);
  void destroy_later(VkPipelineLayout h);
  void destroy_later(VkShaderModule h);
  void destroy_later(VkSampler h);
  void destroy_later(VkDescriptorSetLayout h);
  void destroy_later(VkDescriptorPool h);
  /// Objects created by this Device and not yet retired (0 at a clean shutdown).
  int64_t live_objects() const;

  // ---- memory
  /// Index of a memory type in type_bits with all `required` flags, preferring
  /// one that also has all `preferred` flags; nullopt when none qualifies.
  std::optional<uint32_t> find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                                           VkMemoryPropertyFlags preferred = 0) const;
  /// One allocation of a memory type chosen by find_memory_type() for
  /// `requirements` (one allocation per buffer or image; enough here). `what`
  /// names the user in errors. `flags` receives the chosen type's properties.
  Result<Unique<VkDeviceMemory>> allocate_memory(const VkMemoryRequirements& requirements,
                                                 VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred,
                                                 const char* what, VkMemoryPropertyFlags* flags = nullptr);

  VkDevice vk() const { return device_; }
  Context& context() const { return context_; }

 private:
  struct DeletionList {
    std::vector<VkBuffer> buffers;
    std::vector<VkImage> images;
    std::vector<VkImageView> image_views;
    std::vector<VkDeviceMemory> memory;
    std::vector<VkFramebuffer> framebuffers;
    std::vector<VkRenderPass> render_passes;
    std::vector<VkPipeline> pipelines;
    std::vector<VkPipelineLayout> pipeline_layouts;
    std::vector<VkShaderModule> shader_modules;
    std::vector<VkSampler> samplers;
    std::vector<VkDescriptorSetLayout> set_layouts;
    std::vector<VkDescriptorPool> descriptor_pools;
  };
  struct PerFrame {
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    FrameTicket submitted = 0;  // frame number of the last submission from this slot
    bool pending = false;       // submitted and not yet waited for
    DeletionList deletions;     // guarded by deletion_mutex_
  };

  explicit Device(Context& context);
  PerFrame& current() { return frames_[frame_number_ % kFramesInFlight]; }
  Status wait_slot(PerFrame& f);
  void note_created(int64_t n = 1);
  void run_deletions(DeletionList& list);
  template <class T>
  void retire(std::vector<T> DeletionList::*member, T h);

  Context& context_;
  VkDevice device_;
  std::array<PerFrame, kFramesInFlight> frames_{};
  uint64_t frame_number_ = 0;
  bool recording_ = false;
  mutable std::mutex deletion_mutex_;
  int64_t live_ = 0;  // guarded by deletion_mutex_
};

template <class T>
void Unique<T>::reset() {
  if (handle_ != T{} && device_) device_->destroy_later(std::exchange(handle_, T{}));
}

}  // namespace rtm::engine
