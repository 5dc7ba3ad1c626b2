// Image: creation through the Device (2D, optimal tiling, one view), moves, retirement.
#include "engine/gpu/device.h"

#include <cassert>
#include <cstring>
#include <string>

namespace rtm::engine {

Result<Image> Device::create_image(const ImageCreateInfo& info) {
  if (info.width == 0 || info.height == 0) return make_error("create_image: width and height must be > 0");
  const auto& limits = context_.properties().limits;
  if (info.width > limits.maxImageDimension2D || info.height > limits.maxImageDimension2D)
    return make_error("create_image: " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                      " exceeds maxImageDimension2D " + std::to_string(limits.maxImageDimension2D));
  Image img;
  img.device_ = this;
  img.format_ = info.format;
  img.extent_ = {info.width, info.height};
  VkImageCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = info.format;
  ici.extent = {info.width, info.height, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = info.usage;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  if (VkResult r = vkCreateImage(device_, &ici, nullptr, &img.image_); r != VK_SUCCESS)
    return vk_error("vkCreateImage", r);
  note_created();
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, img.image_, &req);
  auto type = find_memory_type(req.memoryTypeBits, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (!type) return make_error("create_image: no memory type for the image");
  VkMemoryAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = *type;
  if (VkResult r = vkAllocateMemory(device_, &ai, nullptr, &img.memory_); r != VK_SUCCESS)
    return vk_error("vkAllocateMemory (image)", r);
  note_created();
  if (VkResult r = vkBindImageMemory(device_, img.image_, img.memory_, 0); r != VK_SUCCESS)
    return vk_error("vkBindImageMemory", r);
  VkImageViewCreateInfo vci{};
  vci.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
  vci.image = img.image_;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = info.format;
  vci.subresourceRange = {info.aspect, 0, 1, 0, 1};
  if (VkResult r = vkCreateImageView(device_, &vci, nullptr, &img.view_); r != VK_SUCCESS)
    return vk_error("vkCreateImageView", r);
  note_created();
  return img;
}

Image::Image(Image&& o) noexcept
    : device_(o.device_),
      image_(std::exchange(o.image_, VK_NULL_HANDLE)),
      memory_(std::exchange(o.memory_, VK_NULL_HANDLE)),
      view_(std::exchange(o.view_, VK_NULL_HANDLE)),
      format_(o.format_),
      extent_(o.extent_) {}

Image& Image::operator=(Image&& o) noexcept {
  if (this != &o) {
    reset();
    device_ = o.device_;
    image_ = std::exchange(o.image_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    format_ = o.format_;
    extent_ = o.extent_;
  }
  return *this;
}

void Image::reset() {
  if (!device_) return;
  device_->destroy_later(std::exchange(view_, VK_NULL_HANDLE));
  device_->destroy_later(std::exchange(image_, VK_NULL_HANDLE));
  device_->destroy_later(std::exchange(memory_, VK_NULL_HANDLE));
}

}  // namespace rtm::engine
