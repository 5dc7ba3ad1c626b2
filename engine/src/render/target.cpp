// OffscreenTarget: images, render pass, framebuffer, readback.
#include "engine/render/target.h"

#include <cstring>

namespace rtm::engine {

Result<Unique<VkRenderPass>> create_offscreen_render_pass(Device& device) {
  VkAttachmentDescription att[2]{};
  att[0].format = kColorFormat;
  att[0].samples = VK_SAMPLE_COUNT_1_BIT;
  att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;  // cleared anyway
  att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  att[1].format = kDepthFormat;
  att[1].samples = VK_SAMPLE_COUNT_1_BIT;
  att[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[1].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att[1].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[1].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;

  VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &color_ref;
  sub.pDepthStencilAttachment = &depth_ref;

  // In: the previous frame's readback copy (transfer read of color) and its
  // depth writes must finish before this frame clears the same images.
  // Out: color writes before the readback copy.
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                         VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  deps[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;

  VkRenderPassCreateInfo rpi{};
  rpi.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO;
  rpi.attachmentCount = 2;
  rpi.pAttachments = att;
  rpi.subpassCount = 1;
  rpi.pSubpasses = &sub;
  rpi.dependencyCount = 2;
  rpi.pDependencies = deps;
  VkRenderPass rp = VK_NULL_HANDLE;
  if (VkResult r = vkCreateRenderPass(device.vk(), &rpi, nullptr, &rp); r != VK_SUCCESS)
    return vk_error("vkCreateRenderPass", r);
  return device.own(rp);
}

Result<OffscreenTarget> OffscreenTarget::create(Device& device, VkRenderPass render_pass, uint32_t width,
                                                uint32_t height) {
  OffscreenTarget t;
  auto color = device.create_image({width, height, kColorFormat,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                    VK_IMAGE_ASPECT_COLOR_BIT});
  if (!color) return color.error();
  t.color_ = std::move(color).value();
  auto depth = device.create_image(
      {width, height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT});
  if (!depth) return depth.error();
  t.depth_ = std::move(depth).value();

  VkImageView views[2] = {t.color_.view(), t.depth_.view()};
  VkFramebufferCreateInfo fci{};
  fci.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO;
  fci.renderPass = render_pass;
  fci.attachmentCount = 2;
  fci.pAttachments = views;
  fci.width = width;
  fci.height = height;
  fci.layers = 1;
  VkFramebuffer fb = VK_NULL_HANDLE;
  if (VkResult r = vkCreateFramebuffer(device.vk(), &fci, nullptr, &fb); r != VK_SUCCESS)
    return vk_error("vkCreateFramebuffer", r);
  t.framebuffer_ = device.own(fb);

  auto rb = device.create_buffer({VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  MemoryUsage::readback, nullptr});
  if (!rb) return rb.error();
  t.readback_ = std::move(rb).value();
  return t;
}

void OffscreenTarget::record_readback(VkCommandBuffer cmd) const {
  // The previous frame's copy into the same buffer (write-after-write across frames).
  VkBufferMemoryBarrier prior{};
  prior.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
  prior.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  prior.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  prior.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  prior.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  prior.buffer = readback_.vk();
  prior.offset = 0;
  prior.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 1, &prior,
                       0, nullptr);
  VkBufferImageCopy region{};
  region.bufferOffset = 0;
  region.bufferRowLength = 0;  // tightly packed
  region.bufferImageHeight = 0;
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {width(), height(), 1};
  vkCmdCopyImageToBuffer(cmd, color_.vk(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.vk(), 1, &region);
  VkBufferMemoryBarrier b{};
  b.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
  b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.buffer = readback_.vk();
  b.offset = 0;
  b.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &b, 0,
                       nullptr);
}

Result<CpuImage> OffscreenTarget::read_back(Device& device) {
  if (last_frame_ == 0) return make_error("read_back: nothing was rendered into this target");
  if (Status s = device.wait(last_frame_); !s) return s.error();
  readback_.invalidate();
  CpuImage img;
  img.width = width();
  img.height = height();
  img.rgba.resize(static_cast<std::size_t>(width()) * height() * 4);
  std::memcpy(img.rgba.data(), readback_.mapped(), img.rgba.size());
  return img;
}

}  // namespace rtm::engine
