// Pipeline barriers (engine/gpu/barriers.h).
#include "engine/gpu/barriers.h"

#include <cstdint>

namespace rtm::engine {

// Positional aggregates in the order of the Vulkan structs' members.
VkBufferMemoryBarrier buffer_barrier(VkBuffer buffer, VkAccessFlags src_access, VkAccessFlags dst_access) {
  return {VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER, nullptr, src_access, dst_access, VK_QUEUE_FAMILY_IGNORED,
          VK_QUEUE_FAMILY_IGNORED, buffer, 0, VK_WHOLE_SIZE};
}

VkImageMemoryBarrier image_barrier(VkImage image, VkAccessFlags src_access, VkAccessFlags dst_access,
                                   VkImageLayout old_layout, VkImageLayout new_layout, VkImageAspectFlags aspect) {
  return {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER, nullptr, src_access, dst_access, old_layout, new_layout,
          VK_QUEUE_FAMILY_IGNORED, VK_QUEUE_FAMILY_IGNORED, image, {aspect, 0, 1, 0, 1}};
}

void pipeline_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stages, VkPipelineStageFlags dst_stages,
                      std::span<const VkBufferMemoryBarrier> buffers, std::span<const VkImageMemoryBarrier> images) {
  vkCmdPipelineBarrier(cmd, src_stages, dst_stages, 0, 0, nullptr, static_cast<uint32_t>(buffers.size()),
                       buffers.data(), static_cast<uint32_t>(images.size()), images.data());
}

}  // namespace rtm::engine
