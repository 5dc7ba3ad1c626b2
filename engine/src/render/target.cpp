// OffscreenTarget: images, render pass, framebuffer, readback.
#include "engine/render/target.h"

#include "engine/gpu/barriers.h"

#include <cstring>

namespace rtm::engine {

Result<Unique<VkRenderPass>> create_offscreen_render_pass(Device& device) {
  // {flags, format, samples, load, store, stencil load, stencil store, initial, final layout}
  const VkAttachmentDescription att[2] = {
      // Color: cleared (its old contents are not needed), stored, left for the readback copy.
      {0, kColorFormat, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_STORE,
       VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
       VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
      {0, kDepthFormat, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_DONT_CARE,
       VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
       VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL}};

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
  // {src subpass, dst subpass, src stages, dst stages, src access, dst access, flags}
  const VkSubpassDependency deps[2] = {
      {VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
       VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
       VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
       VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
           VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
       0},
      {0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
       VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT, 0}};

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
  pipeline_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                   buffer_barrier(readback_.vk(), VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_WRITE_BIT));
  VkBufferImageCopy region{};
  region.bufferOffset = 0;
  region.bufferRowLength = 0;  // tightly packed
  region.bufferImageHeight = 0;
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {width(), height(), 1};
  vkCmdCopyImageToBuffer(cmd, color_.vk(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.vk(), 1, &region);
  pipeline_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                   buffer_barrier(readback_.vk(), VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_HOST_READ_BIT));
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
