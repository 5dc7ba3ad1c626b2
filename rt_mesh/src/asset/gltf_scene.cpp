// The scene graph of a glTF (asset/scene.h SceneGraph): materials with their
// base-color texture and sampler, the images' encoded bytes, and the mesh
// instances of the default scene with their world matrices.
#include "gltf_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace rtm::gltf_io {
namespace {

using Mat = std::array<double, 16>;  // column major

Mat multiply(const Mat& a, const Mat& b) {
  Mat r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[std::size_t(k * 4 + row)] * b[std::size_t(c * 4 + k)];
      r[std::size_t(c * 4 + row)] = s;
    }
  return r;
}

Mat identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

/// The node's local matrix: `matrix`, or T * R * S.
Mat local_matrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    Mat m{};
    for (std::size_t i = 0; i < 16; ++i) m[i] = n.matrix[i];
    return m;
  }
  Mat t = identity(), r = identity(), s = identity();
  if (n.translation.size() == 3) t[12] = n.translation[0], t[13] = n.translation[1], t[14] = n.translation[2];
  if (n.rotation.size() == 4) {
    double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (len > 0) x /= len, y /= len, z /= len, w /= len;
    r[0] = 1 - 2 * (y * y + z * z), r[1] = 2 * (x * y + z * w), r[2] = 2 * (x * z - y * w);
    r[4] = 2 * (x * y - z * w), r[5] = 1 - 2 * (x * x + z * z), r[6] = 2 * (y * z + x * w);
    r[8] = 2 * (x * z + y * w), r[9] = 2 * (y * z - x * w), r[10] = 1 - 2 * (x * x + y * y);
  }
  if (n.scale.size() == 3) s[0] = n.scale[0], s[5] = n.scale[1], s[10] = n.scale[2];
  return multiply(t, multiply(r, s));
}

bool finite(const Mat& m) {
  for (double v : m)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

Result<SceneGraph> read_scene_graph(const tinygltf::Model& m, const std::string& file) {
  SceneGraph g;
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const tinygltf::Image& im = m.images[i];
    ImageInfo info;
    info.name = im.name;
    info.uri = is_data_uri(im.uri) ? std::string("data:") : im.uri;
    info.mime_type = im.mimeType;
    if (im.bufferView >= 0) {
      const std::string what = file + ": images[" + str(i) + "]";
      if (std::size_t(im.bufferView) >= m.bufferViews.size()) return make_error(what + ": bufferView out of range");
      const tinygltf::BufferView& v = m.bufferViews[std::size_t(im.bufferView)];
      if (v.buffer < 0 || std::size_t(v.buffer) >= m.buffers.size() ||
          v.byteOffset > m.buffers[std::size_t(v.buffer)].data.size() ||
          v.byteLength > m.buffers[std::size_t(v.buffer)].data.size() - v.byteOffset)
        return make_error(what + ": bufferViews[" + str(std::size_t(im.bufferView)) + "] exceeds its buffer");
      const auto& data = m.buffers[std::size_t(v.buffer)].data;
      info.bytes.assign(data.begin() + std::ptrdiff_t(v.byteOffset),
                        data.begin() + std::ptrdiff_t(v.byteOffset + v.byteLength));
    } else {
      info.bytes.assign(im.image.begin(), im.image.end());
    }
    if (info.mime_type.empty()) info.mime_type = sniff_mime(info.bytes.data(), info.bytes.size());
    g.images.push_back(std::move(info));
  }
  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    const tinygltf::Material& mat = m.materials[i];
    MaterialInfo info;
    info.name = mat.name;
    const auto& f = mat.pbrMetallicRoughness.baseColorFactor;
    for (std::size_t c = 0; c < 4 && c < f.size(); ++c)
      info.base_color_factor[c] = std::isfinite(f[c]) ? float(std::clamp(f[c], 0.0, 1.0)) : 1.0f;
    info.double_sided = mat.doubleSided;
    const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
    if (tex >= 0 && std::size_t(tex) < m.textures.size()) {
      const tinygltf::Texture& t = m.textures[std::size_t(tex)];
      if (t.source >= 0 && std::size_t(t.source) < m.images.size()) info.base_color.image = t.source;
      info.base_color.texcoord = mat.pbrMetallicRoughness.baseColorTexture.texCoord;
      if (t.sampler >= 0 && std::size_t(t.sampler) < m.samplers.size()) {
        const tinygltf::Sampler& s = m.samplers[std::size_t(t.sampler)];
        info.base_color.mag_filter = s.magFilter, info.base_color.min_filter = s.minFilter;
        info.base_color.wrap_s = s.wrapS, info.base_color.wrap_t = s.wrapT;
      }
    }
    g.materials.push_back(std::move(info));
  }
  // The default scene (or scene 0; or every node without a parent when there
  // is no scene), walked depth first; a node met twice (a cycle, or a node
  // shared by two parents, both invalid glTF) is refused.
  std::vector<int> roots;
  if (!m.scenes.empty()) {
    const std::size_t s = m.defaultScene >= 0 && std::size_t(m.defaultScene) < m.scenes.size() ? std::size_t(m.defaultScene) : 0;
    roots = m.scenes[s].nodes;
  } else {
    std::vector<std::uint8_t> child(m.nodes.size(), 0);
    for (const tinygltf::Node& n : m.nodes)
      for (int c : n.children)
        if (c >= 0 && std::size_t(c) < m.nodes.size()) child[std::size_t(c)] = 1;
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }
  std::vector<std::uint8_t> seen(m.nodes.size(), 0);
  std::vector<std::pair<int, Mat>> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, identity()});
  while (!stack.empty()) {
    auto [ni, parent] = stack.back();
    stack.pop_back();
    const std::string where = file + ": nodes[" + std::to_string(ni) + "]";
    if (ni < 0 || std::size_t(ni) >= m.nodes.size()) return make_error(where + ": out of range");
    if (seen[std::size_t(ni)]++) return make_error(where + ": reached twice (a cycle or two parents)");
    const tinygltf::Node& n = m.nodes[std::size_t(ni)];
    const Mat world = multiply(parent, local_matrix(n));
    if (!finite(world)) return make_error(where + ": transform is not finite");
    if (n.mesh >= 0) {
      if (std::size_t(n.mesh) >= m.meshes.size()) return make_error(where + ": mesh out of range");
      MeshInstance inst;
      inst.node = ni, inst.mesh = n.mesh, inst.name = n.name;
      for (std::size_t i = 0; i < 16; ++i) inst.world[i] = float(world[i]);
      g.instances.push_back(std::move(inst));
    }
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.push_back({*c, world});
  }
  return g;
}

}  // namespace rtm::gltf_io
