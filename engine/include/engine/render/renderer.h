// engine/renderer.h — draws a GpuMesh into an OffscreenTarget and reads it back.
//
// The Renderer owns the offscreen render pass and the mesh pipelines (filled,
// and wireframe when the device has fillModeNonSolid). Each draw_indexed() is
// one frame of the Device: clear, draw, optional wireframe overlay, copy to the
// target's readback buffer, submit. read_back() waits only for that frame.
//
// Threads: all calls from the render thread.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <glm/glm.hpp>

#include "engine/gpu/device.h"
#include "engine/render/material.h"
#include "engine/render/mesh.h"
#include "engine/render/pipeline.h"
#include "engine/render/target.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

struct RendererOptions {
  /// Folder with mesh.vert.spv / mesh.frag.spv; empty = default_shader_dir().
  std::string shader_dir;
};

struct DrawParams {
  glm::mat4 view_proj{1.0f};  // see view_projection()
  /// Direction the light travels (world space); need not be normalized.
  glm::vec3 light_dir{-0.4f, -0.5f, -0.75f};
  float morph_t = 0.0f;       // 0 = source positions, 1 = morph target
  glm::vec4 clear_color{0.08f, 0.09f, 0.11f, 1.0f};
  bool chart_colors = false;  // color by chart id instead of one base color
  bool wireframe = false;     // dark edge overlay; skipped (see DrawResult) without fillModeNonSolid
  /// a > 0.5: back faces are drawn in this flat rgb. With the clear color, a
  /// crack in a closed, consistently oriented mesh shows as background.
  glm::vec4 back_face_color{0.0f};
};

/// The buffers of one indexed draw, not owned (a GpuMesh, or an RT mesh
/// instance's shown index buffer). uint32 indices, MeshVertex vertices.
struct MeshDraw {
  VkBuffer vertices = VK_NULL_HANDLE;
  VkBuffer indices = VK_NULL_HANDLE;
  uint32_t index_count = 0;
  float morph_t = 0.0f;  // this draw's morph t (the t its connectivity was built for)
  glm::mat4 model{1.0f};  // the node's world matrix (glTF node hierarchy)
  /// Base colour: null = the engine's grey (times COLOR_0); else the
  /// material's factor x texture x COLOR_0. Owned elsewhere, alive until the
  /// frame completes.
  const Material* material = nullptr;
  /// Face normals from the screen-space derivatives of the position (a glTF
  /// primitive without NORMAL), instead of the vertex normals.
  bool flat_normals = false;
  /// The morph's path keys (0: the straight blend) and its offsets, one
  /// MeshPath per vertex (null: none; the draw reads zeros).
  uint32_t path_keys = 0;
  VkBuffer path = VK_NULL_HANDLE;
};

struct DrawResult {
  FrameTicket frame = 0;
  bool wireframe_drawn = false;
  /// Wireframe was asked for but the device lacks fillModeNonSolid.
  bool wireframe_skipped = false;
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(Device& device, const RendererOptions& options = {});

  /// A color + depth target of this size (> 0, within device limits).
  Result<OffscreenTarget> create_target(uint32_t width, uint32_t height);

  /// Renders `mesh` (all of its index_count indices) into `target`.
  /// Precondition: no Device frame is open.
  Result<DrawResult> draw_indexed(OffscreenTarget& target, const GpuMesh& mesh, const DrawParams& params);
  /// One frame drawing several meshes (buffers owned elsewhere; they must
  /// stay alive until the frame completes: retire them through the Device).
  /// Each draw uses its own MeshDraw::morph_t; params.morph_t is ignored.
  Result<DrawResult> draw(OffscreenTarget& target, std::span<const MeshDraw> meshes, const DrawParams& params);

  /// A material: uploads `info.base_color` (if any) with its mip chain in a
  /// frame of its own. Precondition: no Device frame is open.
  Result<std::unique_ptr<Material>> create_material(const MaterialCreateInfo& info);
  VkDescriptorSetLayout material_layout() const { return material_layout_.get(); }

  /// Waits for the last frame drawn into `target` and returns its pixels.
  Result<CpuImage> read_back(OffscreenTarget& target);

  bool wireframe_supported() const { return static_cast<bool>(wire_[0]); }
  Device& device() const { return device_; }

 private:
  explicit Renderer(Device& device) : device_(device) {}
  Device& device_;
  Unique<VkRenderPass> render_pass_;
  Unique<VkDescriptorSetLayout> material_layout_;
  std::unique_ptr<Material> default_material_;  // 1x1 white texture, for draws without a material
  Pipeline fill_[2];  // [MeshDraw has a path buffer]
  Pipeline wire_[2];
  Buffer zero_path_;  // one zero MeshPath, binding 1 of draws without a path
};

/// Right-handed look-at camera with a Vulkan depth range [0, 1]. The renderer
/// flips y in the viewport, so the image is upright with +y up.
glm::mat4 view_projection(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up, float fovy_radians,
                          float aspect, float z_near, float z_far);

}  // namespace rtm::engine
