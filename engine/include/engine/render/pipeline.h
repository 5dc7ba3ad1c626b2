// engine/pipeline.h — the mesh graphics pipeline built from the SPIR-V that the
// build compiles from shaders/mesh.vert and shaders/mesh.frag.
//
// Vertex inputs match mesh.vert (one interleaved binding, MeshVertex); push
// constants match its Push block (MeshPushConstants). Depth test on, back-face
// culling off (the rebuilt index lists carry no orientation guarantee across
// charts; mesh.frag flips the normal on back faces).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/device.h"
#include "engine/gpu/handle.h"
#include "rt_mesh/asset/morph.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

/// One vertex as mesh.vert reads it (locations 0..6).
struct MeshVertex {
  glm::vec3 position{0.0f};       // location 0: source position (t = 0)
  glm::vec3 target{0.0f};         // location 1: morph target position (t = 1)
  glm::vec3 normal{0.0f, 0.0f, 1.0f};         // location 2
  glm::vec3 target_normal{0.0f, 0.0f, 1.0f};  // location 3
  uint32_t chart = 0;             // location 4: chart id (uint)
  glm::vec2 uv{0.0f};             // location 5: TEXCOORD_0
  glm::vec4 color{1.0f};          // location 6: COLOR_0 (white when the asset has none)
};
static_assert(sizeof(MeshVertex) == 19 * 4, "MeshVertex must be tightly packed");

/// Binding 1, locations 7..9: a morph's path offsets at its keys
/// (MorphMesh::path_offsets, regrouped per vertex by rt_mesh_path), weighted in mesh.vert by the hats of t. Only morph
/// draws carry a buffer of these (MeshDraw::path); the others read one zero
/// entry (the static pipeline's binding 1 has stride 0), so a static vertex
/// stays 76 bytes.
struct MeshPath {
  glm::vec3 offset[3]{glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f)};
};
static_assert(sizeof(MeshPath) == 9 * 4, "MeshPath must be tightly packed");
static_assert(rtm::kMaxMorphPathKeys == 3, "mesh.vert reads three path offsets");

/// Bits of MeshPushConstants::light's w (as uint bits).
/// Bits 8..9: the morph's path keys (mesh.vert).
enum MeshFlags : uint32_t { kChartColors = 1, kWireframe = 2, kMaterial = 4, kFlatNormals = 8, kMirrored = 16 };
inline constexpr uint32_t kPathKeysShift = 8;

/// mesh.vert / mesh.frag push constant block: 128 bytes, the guaranteed
/// minimum of maxPushConstantsSize. Per draw: the model's matrix is folded in
/// (mvp, and the normal matrix's columns); small values ride in the w's as
/// bits (glm::uintBitsToFloat / packUnorm4x8).
struct MeshPushConstants {
  glm::mat4 mvp{1.0f};
  glm::vec4 normal0{1, 0, 0, 0};  // normal matrix column 0; w: morph t
  glm::vec4 normal1{0, 1, 0, 0};  // column 1; w: base-color factor (packUnorm4x8 bits)
  glm::vec4 normal2{0, 0, 1, 0};  // column 2; w: back-face colour (packUnorm4x8 bits; a > 0.5: flat back faces)
  glm::vec4 light{0.0f, 0.0f, -1.0f, 0.0f};  // xyz: direction the light travels (world); w: MeshFlags bits
};
static_assert(sizeof(MeshPushConstants) == 128, "push block is 128 bytes in GLSL std430");

struct MeshPipelineCreateInfo {
  /// Folder holding mesh.vert.spv and mesh.frag.spv; empty = the build's
  /// shader folder (default_shader_dir()).
  std::string shader_dir;
  VkRenderPass render_pass = VK_NULL_HANDLE;  // from create_offscreen_render_pass
  /// VK_POLYGON_MODE_LINE with a small depth bias toward the viewer, for an
  /// overlay drawn over the filled mesh. Requires fillModeNonSolid.
  bool wireframe = false;
  /// Binding 1 (MeshPath) advances per vertex; false: stride 0, every vertex
  /// reads the one entry bound there (the renderer's zero path).
  bool morph_path = false;
  /// Set 0: binding 0, the material's combined image sampler (fragment);
  /// Renderer::material_layout().
  VkDescriptorSetLayout material_layout = VK_NULL_HANDLE;
};

class Pipeline {
 public:
  VkPipeline vk() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  explicit operator bool() const { return static_cast<bool>(pipeline_); }

 private:
  friend Result<Pipeline> create_mesh_pipeline(Device&, const MeshPipelineCreateInfo&);
  Unique<VkPipelineLayout> layout_;
  Unique<VkPipeline> pipeline_;
};

/// Fails with the file name when a SPIR-V file is missing, empty or malformed,
/// or with the VkResult when creation fails; fails when wireframe is asked for
/// on a device without fillModeNonSolid.
Result<Pipeline> create_mesh_pipeline(Device& device, const MeshPipelineCreateInfo& info);

/// Reads a SPIR-V binary (size a multiple of 4, magic 0x07230203).
Result<std::vector<uint32_t>> load_spirv(const std::string& path);

/// Where the SPIR-V is looked for when no folder is given: $RTMESH_SHADER_DIR
/// if set, else ${CMAKE_BINARY_DIR}/shaders of the build that compiled the
/// engine if it still holds them, else the install prefix's share/rtmesh/shaders.
std::string default_shader_dir();

}  // namespace rtm::engine
