// Mesh pipeline: SPIR-V loading, vertex layout, fixed-function state.
#include "engine/render/pipeline.h"

#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#ifndef RTMESH_SHADER_DIR
#error "RTMESH_SHADER_DIR must name the folder with the compiled SPIR-V (set by engine/CMakeLists.txt)"
#endif

namespace rtm::engine {

std::string default_shader_dir() {
  // $RTMESH_SHADER_DIR, else the build tree's SPIR-V, else the install prefix's
  // (an installed library is used after its build folder is gone).
  if (const char* env = std::getenv("RTMESH_SHADER_DIR"); env && *env) return env;
  std::error_code ec;
  if (std::filesystem::exists(std::string(RTMESH_SHADER_DIR) + "/mesh.vert.spv", ec)) return RTMESH_SHADER_DIR;
#ifdef RTMESH_INSTALL_SHADER_DIR
  if (std::filesystem::exists(std::string(RTMESH_INSTALL_SHADER_DIR) + "/mesh.vert.spv", ec))
    return RTMESH_INSTALL_SHADER_DIR;
#endif
  return RTMESH_SHADER_DIR;
}

Result<std::vector<uint32_t>> load_spirv(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return make_error(path + ": cannot open SPIR-V file (was target rtmesh_shaders built?)");
  const std::streamoff bytes = in.tellg();
  if (bytes <= 0 || bytes % 4 != 0) return make_error(path + ": not SPIR-V (size is not a positive multiple of 4)");
  std::vector<uint32_t> words(static_cast<std::size_t>(bytes) / 4);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(words.data()), bytes);
  if (!in) return make_error(path + ": read failed");
  if (words[0] != 0x07230203u) return make_error(path + ": not SPIR-V (bad magic number)");
  return words;
}

namespace {

Result<Unique<VkShaderModule>> load_module(Device& device, const std::string& path) {
  auto code = load_spirv(path);
  if (!code) return code.error();
  VkShaderModuleCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  ci.codeSize = code->size() * 4;
  ci.pCode = code->data();
  VkShaderModule m = VK_NULL_HANDLE;
  if (VkResult r = vkCreateShaderModule(device.vk(), &ci, nullptr, &m); r != VK_SUCCESS)
    return vk_error("vkCreateShaderModule(" + path + ")", r);
  return device.own(m);
}

}  // namespace

Result<Pipeline> create_mesh_pipeline(Device& device, const MeshPipelineCreateInfo& info) {
  if (!info.render_pass) return make_error("create_mesh_pipeline: render_pass is null");
  if (info.wireframe && !device.context().fill_mode_non_solid())
    return make_error("create_mesh_pipeline: wireframe needs the fillModeNonSolid feature");
  const std::string dir = info.shader_dir.empty() ? default_shader_dir() : info.shader_dir;
  auto vert = load_module(device, dir + "/mesh.vert.spv");
  if (!vert) return vert.error();
  auto frag = load_module(device, dir + "/mesh.frag.spv");
  if (!frag) return frag.error();

  Pipeline p;
  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                           sizeof(MeshPushConstants)};
  VkPipelineLayoutCreateInfo lci{};
  lci.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  lci.pushConstantRangeCount = 1;
  lci.pPushConstantRanges = &push;
  if (!info.material_layout) return make_error("create_mesh_pipeline: material_layout is null");
  lci.setLayoutCount = 1;
  lci.pSetLayouts = &info.material_layout;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  if (VkResult r = vkCreatePipelineLayout(device.vk(), &lci, nullptr, &layout); r != VK_SUCCESS)
    return vk_error("vkCreatePipelineLayout", r);
  p.layout_ = device.own(layout);

  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vert->get();
  stages[0].pName = "main";
  stages[1].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = frag->get();
  stages[1].pName = "main";

  const VkVertexInputBindingDescription bindings[2] = {
      {0, sizeof(MeshVertex), VK_VERTEX_INPUT_RATE_VERTEX},
      {1, info.morph_path ? uint32_t(sizeof(MeshPath)) : 0u, VK_VERTEX_INPUT_RATE_VERTEX}};
  VkVertexInputAttributeDescription attrs[10] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(MeshVertex, position)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(MeshVertex, target)},
      {2, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(MeshVertex, normal)},
      {3, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(MeshVertex, target_normal)},
      {4, 0, VK_FORMAT_R32_UINT, offsetof(MeshVertex, chart)},
      {5, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(MeshVertex, uv)},
      {6, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(MeshVertex, color)},
      {7, 1, VK_FORMAT_R32G32B32_SFLOAT, 0},
      {8, 1, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(sizeof(glm::vec3))},
      {9, 1, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(2 * sizeof(glm::vec3))},
  };
  VkPipelineVertexInputStateCreateInfo vi{};
  vi.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
  vi.vertexBindingDescriptionCount = 2;
  vi.pVertexBindingDescriptions = bindings;
  vi.vertexAttributeDescriptionCount = 10;
  vi.pVertexAttributeDescriptions = attrs;

  VkPipelineInputAssemblyStateCreateInfo ia{};
  ia.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;

  // Viewport and scissor are dynamic so one pipeline serves every target size.
  VkPipelineViewportStateCreateInfo vp{};
  vp.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkDynamicState dyn_states[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dyn{};
  dyn.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO;
  dyn.dynamicStateCount = 2;
  dyn.pDynamicStates = dyn_states;

  VkPipelineRasterizationStateCreateInfo rs{};
  rs.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
  rs.polygonMode = info.wireframe ? VK_POLYGON_MODE_LINE : VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  // The renderer flips y with a negative viewport height, so the usual
  // counter-clockwise-is-front convention of glTF meshes holds.
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  if (info.wireframe) {
    // Pull the lines toward the viewer so they win against the filled surface
    // they lie on (depth compare is LESS_OR_EQUAL for the overlay).
    rs.depthBiasEnable = VK_TRUE;
    rs.depthBiasConstantFactor = -2.0f;
    rs.depthBiasSlopeFactor = -1.0f;
  }

  VkPipelineMultisampleStateCreateInfo ms{};
  ms.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

  VkPipelineDepthStencilStateCreateInfo ds{};
  ds.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
  ds.depthTestEnable = VK_TRUE;
  ds.depthWriteEnable = info.wireframe ? VK_FALSE : VK_TRUE;
  ds.depthCompareOp = info.wireframe ? VK_COMPARE_OP_LESS_OR_EQUAL : VK_COMPARE_OP_LESS;

  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask =
      VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{};
  cb.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO;
  cb.attachmentCount = 1;
  cb.pAttachments = &blend;

  VkGraphicsPipelineCreateInfo gci{};
  gci.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO;
  gci.stageCount = 2;
  gci.pStages = stages;
  gci.pVertexInputState = &vi;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vp;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.pDepthStencilState = &ds;
  gci.pColorBlendState = &cb;
  gci.pDynamicState = &dyn;
  gci.layout = p.layout_.get();
  gci.renderPass = info.render_pass;
  gci.subpass = 0;
  VkPipeline pipeline = VK_NULL_HANDLE;
  if (VkResult r = vkCreateGraphicsPipelines(device.vk(), VK_NULL_HANDLE, 1, &gci, nullptr, &pipeline);
      r != VK_SUCCESS)
    return vk_error("vkCreateGraphicsPipelines", r);
  p.pipeline_ = device.own(pipeline);
  return p;  // the shader modules are retired with the handles going out of scope
}

}  // namespace rtm::engine
