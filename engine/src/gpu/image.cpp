// Image: creation through the Device (2D, optimal tiling, one view), moves, retirement.
#include <algorithm>
#include "engine/gpu/device.h"

#include <string>

namespace rtm::engine {

Result<Image> Device::create_image(const ImageCreateInfo& info) {
  if (info.width == 0 || info.height == 0) return make_error("create_image: width and height must be > 0");
  const auto& limits = context_.properties().limits;
  if (info.width > limits.maxImageDimension2D || info.height > limits.maxImageDimension2D)
    return make_error("create_image: " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                      " exceeds maxImageDimension2D " + std::to_string(limits.maxImageDimension2D));
  Image img;
  img.format_ = info.format;
  img.extent_ = {info.width, info.height};
  VkImageCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = info.format;
  ici.extent = {info.width, info.height, 1};
  ici.mipLevels = std::max(1u, info.mip_levels);
  img.mip_levels_ = ici.mipLevels;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = info.usage;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage image = VK_NULL_HANDLE;
  if (VkResult r = vkCreateImage(device_, &ici, nullptr, &image); r != VK_SUCCESS) return vk_error("vkCreateImage", r);
  img.image_ = own(image);
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, image, &req);
  auto memory = allocate_memory(req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "create_image");
  if (!memory) return memory.error();
  img.memory_ = std::move(memory).value();
  if (VkResult r = vkBindImageMemory(device_, image, img.memory_.get(), 0); r != VK_SUCCESS)
    return vk_error("vkBindImageMemory", r);
  VkImageViewCreateInfo vci{};
  vci.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
  vci.image = image;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = info.format;
  vci.subresourceRange = {info.aspect, 0, ici.mipLevels, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  if (VkResult r = vkCreateImageView(device_, &vci, nullptr, &view); r != VK_SUCCESS)
    return vk_error("vkCreateImageView", r);
  img.view_ = own(view);
  return img;
}

Image::Image(Image&&) noexcept = default;
Image& Image::operator=(Image&&) noexcept = default;
Image::~Image() = default;

void Image::reset() {
  view_.reset();
  image_.reset();
  memory_.reset();
}

}  // namespace rtm::engine
