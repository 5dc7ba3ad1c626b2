// engine/target.h — the offscreen render target (color R8G8B8A8_UNORM + depth
// D32_SFLOAT), its render pass and framebuffer, readback to CPU memory and PNG
// output.
//
// Lavapipe is the default device (docs/DESIGN.md "Data flow"), so every frame test
// renders here and reads the pixels back, Filament renderdiff style.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/gpu/device.h"
#include "engine/gpu/handle.h"
#include "engine/gpu/image.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

inline constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

/// Tightly packed RGBA8 pixels, row 0 at the top.
struct CpuImage {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4

  std::array<uint8_t, 4> pixel(uint32_t x, uint32_t y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
    return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
  }
};

/// Writes an RGBA PNG (stb_image_write), through rtm::write_file_atomically
/// (never a half-written file). Fails on an empty image or an unwritable
/// path, naming the path.
Status write_png(const CpuImage& image, const std::string& path);
/// Reads a PNG as RGBA8 (any channel count is expanded). Fails with the path
/// and stb_image's reason.
Result<CpuImage> read_png(const std::string& path);
/// Decodes an encoded PNG or JPEG (a glTF image's bytes) as RGBA8. Anything
/// else (KTX2, WebP, ...) or a broken file fails with `what` and the reason;
/// the caller falls back (a material's factor alone). At most 64 Mpixel.
Result<CpuImage> decode_image(std::span<const uint8_t> bytes, const std::string& what);

/// A render pass for (kColorFormat, kDepthFormat): clears both, stores color
/// and leaves it in TRANSFER_SRC_OPTIMAL for the readback copy. Every
/// OffscreenTarget's framebuffer and every mesh pipeline is compatible with it.
Result<Unique<VkRenderPass>> create_offscreen_render_pass(Device& device);

class OffscreenTarget {
 public:
  /// Color + depth images, a framebuffer for `render_pass` (from
  /// create_offscreen_render_pass) and a host-visible readback buffer.
  static Result<OffscreenTarget> create(Device& device, VkRenderPass render_pass, uint32_t width,
                                        uint32_t height);

  OffscreenTarget() = default;
  OffscreenTarget(OffscreenTarget&&) noexcept = default;
  OffscreenTarget& operator=(OffscreenTarget&&) noexcept = default;

  uint32_t width() const { return color_.extent().width; }
  uint32_t height() const { return color_.extent().height; }
  VkExtent2D extent() const { return color_.extent(); }
  VkFramebuffer framebuffer() const { return framebuffer_.get(); }
  const Image& color() const { return color_; }
  const Image& depth() const { return depth_; }

  /// Records, after the render pass, the copy of the color image into the
  /// readback buffer and the barrier that makes it visible to the host.
  void record_readback(VkCommandBuffer cmd) const;
  /// The frame that last recorded a readback into this target (0: none).
  FrameTicket last_frame() const { return last_frame_; }
  void set_last_frame(FrameTicket t) { last_frame_ = t; }
  /// Waits for last_frame() and copies the pixels out.
  Result<CpuImage> read_back(Device& device);

 private:
  Image color_;
  Image depth_;
  Unique<VkFramebuffer> framebuffer_;
  Buffer readback_;
  FrameTicket last_frame_ = 0;
};

}  // namespace rtm::engine
