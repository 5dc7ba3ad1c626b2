// engine/gpu/image.h — a 2D GPU image with its own memory and one view, made by
// Device::create_image.
//
// Move-only; retired through the Device's per-frame deletion list (device.h).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

#include "engine/gpu/handle.h"

namespace rtm::engine {

class Device;

struct ImageCreateInfo {
  uint32_t width = 0;   // > 0
  uint32_t height = 0;  // > 0
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageUsageFlags usage = 0;
  /// Aspect of the view: COLOR, or DEPTH for depth formats.
  VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
  uint32_t mip_levels = 1;  ///< the view covers them all
};

class Image {
 public:
  Image() = default;
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;
  Image(Image&& o) noexcept;
  Image& operator=(Image&& o) noexcept;
  ~Image();

  VkImage vk() const { return image_.get(); }
  VkImageView view() const { return view_.get(); }
  VkFormat format() const { return format_; }
  VkExtent2D extent() const { return extent_; }
  uint32_t mip_levels() const { return mip_levels_; }
  explicit operator bool() const { return static_cast<bool>(image_); }
  void reset();

 private:
  friend class Device;
  Unique<VkImage> image_;
  Unique<VkDeviceMemory> memory_;
  Unique<VkImageView> view_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{0, 0};
  uint32_t mip_levels_ = 1;
};

}  // namespace rtm::engine
