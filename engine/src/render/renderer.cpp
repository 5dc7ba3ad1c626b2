// Renderer: one frame per draw_indexed — clear, fill pass, wireframe overlay, readback copy.
#include "engine/render/renderer.h"

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>

namespace rtm::engine {

Result<std::unique_ptr<Renderer>> Renderer::create(Device& device, const RendererOptions& options) {
  std::unique_ptr<Renderer> r(new Renderer(device));
  auto rp = create_offscreen_render_pass(device);
  if (!rp) return rp.error();
  r->render_pass_ = std::move(rp).value();
  auto fill = create_mesh_pipeline(device, {options.shader_dir, r->render_pass_.get(), false});
  if (!fill) return fill.error();
  r->fill_ = std::move(fill).value();
  if (device.context().fill_mode_non_solid()) {
    auto wire = create_mesh_pipeline(device, {options.shader_dir, r->render_pass_.get(), true});
    if (!wire) return wire.error();
    r->wire_ = std::move(wire).value();
  }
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
    MeshPushConstants push;
    push.view_proj = params.view_proj;
    push.light_dir_t = glm::vec4(params.light_dir, mesh.morph_t);
    push.params = glm::vec4(params.chart_colors ? 1.0f : 0.0f, 0.0f, 0.0f, 0.0f);
    push.back_color = params.back_face_color;
    VkBuffer vb = mesh.vertices;
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
    vkCmdBindIndexBuffer(cmd, mesh.indices, 0, VK_INDEX_TYPE_UINT32);

    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill_.vk());
    vkCmdPushConstants(cmd, fill_.layout(), stages, 0, sizeof(push), &push);
    vkCmdDrawIndexed(cmd, mesh.index_count, 1, 0, 0, 0);

    if (params.wireframe && wire_) {
      push.params.y = 1.0f;
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, wire_.vk());
      vkCmdPushConstants(cmd, wire_.layout(), stages, 0, sizeof(push), &push);
      vkCmdDrawIndexed(cmd, mesh.index_count, 1, 0, 0, 0);
      result.wireframe_drawn = true;
    }
  }
  result.wireframe_skipped = params.wireframe && !wire_;
  vkCmdEndRenderPass(cmd);
  target.record_readback(cmd);

  auto ticket = device_.end_frame();
  if (!ticket) return ticket.error();
  target.set_last_frame(*ticket);
  result.frame = *ticket;
  return result;
}

Result<CpuImage> Renderer::read_back(OffscreenTarget& target) { return target.read_back(device_); }

glm::mat4 view_projection(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up, float fovy_radians,
                          float aspect, float z_near, float z_far) {
  return glm::perspectiveRH_ZO(fovy_radians, aspect, z_near, z_far) * glm::lookAtRH(eye, center, up);
}

}  // namespace rtm::engine
