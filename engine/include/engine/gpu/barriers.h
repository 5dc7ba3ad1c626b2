// engine/gpu/barriers.h — pipeline barriers in one line each (Granite's
// CommandBuffer::image_barrier / buffer_barrier): the offscreen target's
// readback and the swapchain copy use them instead of filling structs by hand.
//
// Threads: whoever records the command buffer.
#pragma once

#include <vulkan/vulkan.h>

#include <span>

namespace rtm::engine {

/// A barrier on a whole buffer, no queue-family transfer.
VkBufferMemoryBarrier buffer_barrier(VkBuffer buffer, VkAccessFlags src_access, VkAccessFlags dst_access);

/// A barrier on the first mip level and layer of an image, no queue-family
/// transfer; `aspect` COLOR unless given.
VkImageMemoryBarrier image_barrier(VkImage image, VkAccessFlags src_access, VkAccessFlags dst_access,
                                   VkImageLayout old_layout, VkImageLayout new_layout,
                                   VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT);

/// vkCmdPipelineBarrier with these barriers (no global memory barrier).
void pipeline_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stages, VkPipelineStageFlags dst_stages,
                      std::span<const VkBufferMemoryBarrier> buffers,
                      std::span<const VkImageMemoryBarrier> images = {});
inline void pipeline_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stages, VkPipelineStageFlags dst_stages,
                             const VkBufferMemoryBarrier& buffer) {
  pipeline_barrier(cmd, src_stages, dst_stages, std::span(&buffer, 1));
}
inline void pipeline_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stages, VkPipelineStageFlags dst_stages,
                             const VkImageMemoryBarrier& image) {
  pipeline_barrier(cmd, src_stages, dst_stages, {}, std::span(&image, 1));
}

}  // namespace rtm::engine
