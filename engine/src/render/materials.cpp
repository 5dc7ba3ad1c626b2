// The materials of a glTF scene graph (render/materials.h).
#include "engine/render/materials.h"

#include <optional>

#include <glm/gtc/type_ptr.hpp>

#include "engine/render/target.h"

namespace rtm::engine {

Result<std::vector<std::unique_ptr<Material>>> create_scene_materials(
    Renderer& renderer, const SceneGraph& graph, const std::string& file,
    const std::function<void(const std::string&)>& warn) {
  std::vector<std::unique_ptr<Material>> out;
  std::vector<std::optional<CpuImage>> decoded(graph.images.size());
  std::vector<std::uint8_t> tried(graph.images.size(), 0);
  for (std::size_t m = 0; m < graph.materials.size(); ++m) {
    const MaterialInfo& mi = graph.materials[m];
    MaterialCreateInfo ci;
    ci.base_color_factor = glm::make_vec4(mi.base_color_factor);
    const int im = mi.base_color.image;
    if (im >= 0 && std::size_t(im) < graph.images.size()) {
      const std::size_t i = std::size_t(im);
      if (!tried[i]) {
        tried[i] = 1;
        const ImageInfo& info = graph.images[i];
        auto img = decode_image(info.bytes, file + ": images[" + std::to_string(i) + "]" +
                                                (info.uri.empty() || info.uri == "data:" ? "" : " (" + info.uri + ")"));
        if (img)
          decoded[i] = std::move(img).value();
        else if (warn)
          warn(img.error().message + "; its materials show their base-color factor");
      }
      if (decoded[i]) {
        ci.base_color = &*decoded[i];
        ci.sampling = gltf_sampling(mi.base_color.mag_filter, mi.base_color.min_filter, mi.base_color.wrap_s,
                                    mi.base_color.wrap_t);
      }
    }
    auto mat = renderer.create_material(ci);
    if (!mat && ci.base_color) {
      // The texture itself was refused (larger than the device allows, ...): the factor alone.
      if (warn) warn(file + ": materials[" + std::to_string(m) + "]: " + mat.error().message + "; the base-color factor alone");
      ci.base_color = nullptr;
      mat = renderer.create_material(ci);
    }
    if (!mat) return make_error(file + ": materials[" + std::to_string(m) + "]: " + mat.error().message);
    out.push_back(std::move(mat).value());
  }
  return out;
}

}  // namespace rtm::engine
