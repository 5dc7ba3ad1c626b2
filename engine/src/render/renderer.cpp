// Renderer: one frame per draw_indexed — clear, fill pass, wireframe overlay, readback copy.
#include "engine/render/renderer.h"

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>
#include <glm/gtc/type_precision.hpp>

#include <algorithm>
#include <cmath>

#include "engine/gpu/barriers.h"

namespace rtm::engine {

Result<std::unique_ptr<Renderer>> Renderer::create(Device& device, const RendererOptions& options) {
  std::unique_ptr<Renderer> r(new Renderer(device));
  auto rp = create_offscreen_render_pass(device);
  if (!rp) return rp.error();
  r->render_pass_ = std::move(rp).value();
  VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                       nullptr};
  VkDescriptorSetLayoutCreateInfo lci{};
  lci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  lci.bindingCount = 1;
  lci.pBindings = &binding;
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  if (VkResult res = vkCreateDescriptorSetLayout(device.vk(), &lci, nullptr, &layout); res != VK_SUCCESS)
    return vk_error("vkCreateDescriptorSetLayout", res);
  r->material_layout_ = device.own(layout);
  for (const bool path : {false, true}) {
    auto fill = create_mesh_pipeline(device, {options.shader_dir, r->render_pass_.get(), false, path, layout});
    if (!fill) return fill.error();
    r->fill_[path] = std::move(fill).value();
    if (device.context().fill_mode_non_solid()) {
      auto wire = create_mesh_pipeline(device, {options.shader_dir, r->render_pass_.get(), true, path, layout});
      if (!wire) return wire.error();
      r->wire_[path] = std::move(wire).value();
    }
  }
  // The one MeshPath a draw without a path reads (stride 0).
  const MeshPath zero;
  auto zp = device.create_buffer({sizeof(MeshPath), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryUsage::upload, &zero});
  if (!zp) return zp.error();
  r->zero_path_ = std::move(zp).value();
  CpuImage white;
  white.width = white.height = 1;
  white.rgba = {255, 255, 255, 255};
  MaterialCreateInfo def;
  def.base_color = &white;
  def.sampling.mipmaps = false;
  auto m = r->create_material(def);
  if (!m) return m.error();
  r->default_material_ = std::move(m).value();
  return r;
}

Result<OffscreenTarget> Renderer::create_target(uint32_t width, uint32_t height) {
  return OffscreenTarget::create(device_, render_pass_.get(), width, height);
}

Result<DrawResult> Renderer::draw_indexed(OffscreenTarget& target, const GpuMesh& mesh, const DrawParams& params) {
  if (!mesh.vertices || !mesh.indices) return make_error("draw_indexed: mesh has no buffers");
  const MeshDraw one{mesh.vertices.vk(), mesh.indices.vk(), mesh.index_count, params.morph_t};
  return draw(target, std::span<const MeshDraw>(&one, 1), params);
}

Result<DrawResult> Renderer::draw(OffscreenTarget& target, std::span<const MeshDraw> meshes, const DrawParams& params) {
  for (const MeshDraw& m : meshes)
    if (!m.vertices || !m.indices) return make_error("draw: a mesh has no buffers");
  auto begun = device_.begin_frame();
  if (!begun) return begun.error();
  VkCommandBuffer cmd = *begun;

  VkClearValue clears[2]{};
  clears[0].color = {{params.clear_color.r, params.clear_color.g, params.clear_color.b, params.clear_color.a}};
  clears[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo rbi{};
  rbi.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
  rbi.renderPass = render_pass_.get();
  rbi.framebuffer = target.framebuffer();
  rbi.renderArea = {{0, 0}, target.extent()};
  rbi.clearValueCount = 2;
  rbi.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);

  // Negative height (core since 1.1 / VK_KHR_maintenance1) flips y so +y is up.
  const float w = static_cast<float>(target.width()), h = static_cast<float>(target.height());
  VkViewport viewport{0.0f, h, w, -h, 0.0f, 1.0f};
  VkRect2D scissor{{0, 0}, target.extent()};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);

  DrawResult result;
  const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  for (const MeshDraw& mesh : meshes) {
    if (mesh.index_count == 0) continue;
    const Material& material = mesh.material ? *mesh.material : *default_material_;
    MeshPushConstants push;
    push.mvp = params.view_proj * mesh.model;
    // Normals: the inverse transpose of the model's upper 3x3 (normalized in the shader).
    // A singular model (a glTF node scaled to 0 to hide it) has no inverse: its
    // draw is degenerate anyway, so any finite normal matrix will do.
    const glm::mat3 m3(mesh.model);
    const float det = glm::determinant(m3);
    const glm::mat3 nm = std::isfinite(det) && std::abs(det) > 1e-30f ? glm::transpose(glm::inverse(m3)) : glm::mat3(1.0f);
    push.normal0 = glm::vec4(nm[0], mesh.morph_t);
    push.normal1 = glm::vec4(nm[1], glm::uintBitsToFloat(glm::packUnorm4x8(material.base_color_factor())));
    push.normal2 = glm::vec4(nm[2], glm::uintBitsToFloat(glm::packUnorm4x8(params.back_face_color)));
    uint32_t flags = (params.chart_colors ? kChartColors : 0u) | (mesh.material ? kMaterial : 0u) |
                     (mesh.flat_normals ? kFlatNormals : 0u) |
                     (det < 0.0f ? kMirrored : 0u) | (mesh.path ? std::min(mesh.path_keys, 3u) << kPathKeysShift : 0u);
    push.light = glm::vec4(params.light_dir, glm::uintBitsToFloat(flags));
    VkDescriptorSet set = material.descriptor_set();
    const bool path = mesh.path != VK_NULL_HANDLE;
    const VkBuffer vb[2] = {mesh.vertices, path ? mesh.path : zero_path_.vk()};
    const VkDeviceSize offsets[2] = {0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 2, vb, offsets);
    vkCmdBindIndexBuffer(cmd, mesh.indices, 0, VK_INDEX_TYPE_UINT32);

    const Pipeline& fill = fill_[path];
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill.vk());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill.layout(), 0, 1, &set, 0, nullptr);
    vkCmdPushConstants(cmd, fill.layout(), stages, 0, sizeof(push), &push);
    vkCmdDrawIndexed(cmd, mesh.index_count, 1, 0, 0, 0);

    if (params.wireframe && wire_[path]) {
      const Pipeline& wire = wire_[path];
      push.light.w = glm::uintBitsToFloat(flags | kWireframe);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, wire.vk());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, wire.layout(), 0, 1, &set, 0, nullptr);
      vkCmdPushConstants(cmd, wire.layout(), stages, 0, sizeof(push), &push);
      vkCmdDrawIndexed(cmd, mesh.index_count, 1, 0, 0, 0);
      result.wireframe_drawn = true;
    }
  }
  result.wireframe_skipped = params.wireframe && !wire_[0];
  vkCmdEndRenderPass(cmd);
  target.record_readback(cmd);

  auto ticket = device_.end_frame();
  if (!ticket) return ticket.error();
  target.set_last_frame(*ticket);
  result.frame = *ticket;
  return result;
}

Result<CpuImage> Renderer::read_back(OffscreenTarget& target) { return target.read_back(device_); }

TextureSampling gltf_sampling(int mag_filter, int min_filter, int wrap_s, int wrap_t) {
  TextureSampling s;
  s.mag_filter = mag_filter == 9728 ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  switch (min_filter) {
    case 9728: s.min_filter = VK_FILTER_NEAREST, s.mipmaps = false; break;                          // NEAREST
    case 9729: s.min_filter = VK_FILTER_LINEAR, s.mipmaps = false; break;                           // LINEAR
    case 9984: s.min_filter = VK_FILTER_NEAREST, s.mipmap_mode = VK_SAMPLER_MIPMAP_MODE_NEAREST; break;
    case 9985: s.min_filter = VK_FILTER_LINEAR, s.mipmap_mode = VK_SAMPLER_MIPMAP_MODE_NEAREST; break;
    case 9986: s.min_filter = VK_FILTER_NEAREST, s.mipmap_mode = VK_SAMPLER_MIPMAP_MODE_LINEAR; break;
    default: break;  // 9987 and not given: trilinear
  }
  auto wrap = [](int w) {
    return w == 33071 ? VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE
           : w == 33648 ? VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT
                        : VK_SAMPLER_ADDRESS_MODE_REPEAT;
  };
  s.wrap_u = wrap(wrap_s), s.wrap_v = wrap(wrap_t);
  return s;
}

Result<std::unique_ptr<Material>> Renderer::create_material(const MaterialCreateInfo& info) {
  if (device_.in_frame()) return make_error("create_material: a Device frame is open");
  std::unique_ptr<Material> m(new Material);
  m->factor_ = glm::clamp(info.base_color_factor, glm::vec4(0.0f), glm::vec4(1.0f));
  m->textured_ = info.base_color != nullptr;
  CpuImage white;
  white.width = white.height = 1;
  white.rgba = {255, 255, 255, 255};
  const CpuImage& src = info.base_color ? *info.base_color : white;
  if (src.width == 0 || src.height == 0 || src.rgba.size() != std::size_t(src.width) * src.height * 4)
    return make_error("create_material: base-color image has " + std::to_string(src.rgba.size()) + " bytes for " +
                      std::to_string(src.width) + "x" + std::to_string(src.height) + " RGBA8");
  const bool mips = info.sampling.mipmaps && (src.width > 1 || src.height > 1);
  const uint32_t levels =
      mips ? uint32_t(std::floor(std::log2(double(std::max(src.width, src.height))))) + 1 : 1;
  ImageCreateInfo ici;
  ici.width = src.width, ici.height = src.height;
  ici.format = VK_FORMAT_R8G8B8A8_UNORM;
  ici.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
              (levels > 1 ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  ici.mip_levels = levels;
  auto image = device_.create_image(ici);
  if (!image) return image.error();
  m->image_ = std::move(image).value();
  auto staging = device_.create_buffer({src.rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::upload,
                                        src.rgba.data()});
  if (!staging) return staging.error();

  auto begun = device_.begin_frame();
  if (!begun) return begun.error();
  VkCommandBuffer cmd = *begun;
  const VkImage img = m->image_.vk();
  auto barrier = [&](uint32_t level, uint32_t count, VkAccessFlags src_access, VkAccessFlags dst_access,
                     VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage,
                     VkPipelineStageFlags dst_stage) {
    VkImageMemoryBarrier b = image_barrier(img, src_access, dst_access, from, to);
    b.subresourceRange.baseMipLevel = level;
    b.subresourceRange.levelCount = count;
    pipeline_barrier(cmd, src_stage, dst_stage, b);
  };
  barrier(0, levels, 0, VK_ACCESS_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
          VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {src.width, src.height, 1};
  vkCmdCopyBufferToImage(cmd, staging->vk(), img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
  // The mip chain: each level blitted (linear) from the one above.
  int32_t w = int32_t(src.width), h = int32_t(src.height);
  for (uint32_t level = 1; level < levels; ++level) {
    barrier(level - 1, 1, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT,
            VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
            VK_PIPELINE_STAGE_TRANSFER_BIT);
    const int32_t nw = std::max(1, w / 2), nh = std::max(1, h / 2);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level - 1, 0, 1};
    blit.srcOffsets[1] = {w, h, 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
    blit.dstOffsets[1] = {nw, nh, 1};
    vkCmdBlitImage(cmd, img, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit,
                   VK_FILTER_LINEAR);
    w = nw, h = nh;
  }
  if (levels > 1)
    barrier(0, levels - 1, VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_SHADER_READ_BIT,
            VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
            VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
  barrier(levels - 1, 1, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
          VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
          VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
  auto ticket = device_.end_frame();
  if (!ticket) return ticket.error();
  staging->reset();  // retired: destroyed once this frame's fence signals

  VkSamplerCreateInfo sci{};
  sci.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO;
  sci.magFilter = info.sampling.mag_filter;
  sci.minFilter = info.sampling.min_filter;
  sci.mipmapMode = info.sampling.mipmap_mode;
  sci.addressModeU = info.sampling.wrap_u;
  sci.addressModeV = info.sampling.wrap_v;
  sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sci.maxLod = float(levels - 1);
  VkSampler sampler = VK_NULL_HANDLE;
  if (VkResult r = vkCreateSampler(device_.vk(), &sci, nullptr, &sampler); r != VK_SUCCESS)
    return vk_error("vkCreateSampler", r);
  m->sampler_ = device_.own(sampler);
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  VkDescriptorPoolCreateInfo pci{};
  pci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  pci.maxSets = 1;
  pci.poolSizeCount = 1;
  pci.pPoolSizes = &size;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  if (VkResult r = vkCreateDescriptorPool(device_.vk(), &pci, nullptr, &pool); r != VK_SUCCESS)
    return vk_error("vkCreateDescriptorPool", r);
  m->pool_ = device_.own(pool);
  VkDescriptorSetLayout layout = material_layout_.get();
  VkDescriptorSetAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  ai.descriptorPool = pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout;
  if (VkResult r = vkAllocateDescriptorSets(device_.vk(), &ai, &m->set_); r != VK_SUCCESS)
    return vk_error("vkAllocateDescriptorSets", r);
  VkDescriptorImageInfo ii{sampler, m->image_.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet wr{};
  wr.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
  wr.dstSet = m->set_;
  wr.dstBinding = 0;
  wr.descriptorCount = 1;
  wr.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  wr.pImageInfo = &ii;
  vkUpdateDescriptorSets(device_.vk(), 1, &wr, 0, nullptr);
  return m;
}

glm::mat4 view_projection(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up, float fovy_radians,
                          float aspect, float z_near, float z_far) {
  return glm::perspectiveRH_ZO(fovy_radians, aspect, z_near, z_far) * glm::lookAtRH(eye, center, up);
}

}  // namespace rtm::engine
