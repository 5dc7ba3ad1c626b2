// engine/render/material.h — what a draw is shaded with: a base-color factor
// and a base-color texture (RGBA8, mipmapped, with the glTF sampler's
// filters and wraps), bound as descriptor set 0 of the mesh pipeline.
//
// Made by Renderer::create_material (uploads the image in a frame of its
// own); the Renderer keeps a default material (no texture: the engine's grey).
// Threads: render thread. Retired through the Device like its other objects.
#pragma once

#include <vulkan/vulkan.h>

#include <glm/glm.hpp>

#include "engine/gpu/handle.h"
#include "engine/gpu/image.h"

namespace rtm::engine {

struct CpuImage;

struct TextureSampling {
  VkFilter mag_filter = VK_FILTER_LINEAR, min_filter = VK_FILTER_LINEAR;
  VkSamplerMipmapMode mipmap_mode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  bool mipmaps = true;  ///< build the mip chain (blits) and sample it
  VkSamplerAddressMode wrap_u = VK_SAMPLER_ADDRESS_MODE_REPEAT, wrap_v = VK_SAMPLER_ADDRESS_MODE_REPEAT;
};

/// The glTF sampler enums (9728 NEAREST, 9729 LINEAR, 9984.. mipmap modes;
/// 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT, 10497 REPEAT; -1 = not given).
TextureSampling gltf_sampling(int mag_filter, int min_filter, int wrap_s, int wrap_t);

struct MaterialCreateInfo {
  glm::vec4 base_color_factor{1.0f};
  /// RGBA8 texels (sampled as UNORM, like the target), or null for none.
  const CpuImage* base_color = nullptr;
  TextureSampling sampling;
};

class Material {
 public:
  VkDescriptorSet descriptor_set() const { return set_; }
  const glm::vec4& base_color_factor() const { return factor_; }
  bool textured() const { return textured_; }

 private:
  friend class Renderer;
  glm::vec4 factor_{1.0f};
  bool textured_ = false;
  Image image_;
  Unique<VkSampler> sampler_;
  Unique<VkDescriptorPool> pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;  // freed with the pool
};

}  // namespace rtm::engine
