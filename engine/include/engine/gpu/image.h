// engine/image.h — a 2D GPU image with its own memory and one view, made by
// Device::create_image.
//
// Move-only; retired through the Device's per-frame deletion list (device.h).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

namespace rtm::engine {

class Device;

struct ImageCreateInfo {
  uint32_t width = 0;   // > 0
  uint32_t height = 0;  // > 0
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageUsageFlags usage = 0;
  /// Aspect of the view: COLOR, or DEPTH for depth formats.
  VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
};

class Image {
 public:
  Image() = default;
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;
  Image(Image&& o) noexcept;
  Image& operator=(Image&& o) noexcept;
  ~Image() { reset(); }

  VkImage vk() const { return image_; }
  VkImageView view() const { return view_; }
  VkFormat format() const { return format_; }
  VkExtent2D extent() const { return extent_; }
  explicit operator bool() const { return image_ != VK_NULL_HANDLE; }
  void reset();

 private:
  friend class Device;
  Device* device_ = nullptr;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{0, 0};
};

}  // namespace rtm::engine
