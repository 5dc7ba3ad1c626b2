// The scene graph of a glTF (asset/scene.h SceneGraph): materials with their
// base-color texture and sampler, the images' encoded bytes, and the mesh
// instances of the default scene with their world matrices; and the check of
// the node hierarchy that every glTF read runs (check_node_graph).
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

/// One element of `list` (a JSON array of node indices: a node's children or a
/// scene's nodes) as a node index; `where` names the element.
Result<std::size_t> node_index(const json& v, std::size_t nodes, const std::string& where) {
  if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<std::int64_t>() < 0))
    return make_error(where + ": " + v.dump().substr(0, 40) + " is not a node index");
  const std::uint64_t i = v.get<std::uint64_t>();
  if (i >= nodes) return make_error(where + ": node " + str(i) + " out of range (" + str(nodes) + " nodes)");
  return std::size_t(i);
}

/// The node-index array root[key] of `o` (absent: none), every entry checked.
Result<std::vector<std::size_t>> node_list(const json& o, const char* key, std::size_t nodes,
                                           const std::string& where) {
  std::vector<std::size_t> out;
  const auto it = o.find(key);
  if (it == o.end()) return out;
  const std::string w = where + "." + key;
  if (!it->is_array()) return make_error(w + ": not an array");
  for (std::size_t k = 0; k < it->size(); ++k) {
    auto i = node_index((*it)[k], nodes, w + "[" + str(k) + "]");
    if (!i) return i.error();
    out.push_back(i.value());
  }
  return out;
}

}  // namespace

Status check_node_graph(const std::string& F, const json& root) {
  const auto nodes_it = root.find("nodes");
  const auto scenes_it = root.find("scenes");
  if (nodes_it != root.end() && !nodes_it->is_array()) return make_error(F + ": nodes is not an array");
  if (scenes_it != root.end() && !scenes_it->is_array()) return make_error(F + ": scenes is not an array");
  const std::size_t n = nodes_it != root.end() ? nodes_it->size() : 0;
  // References: every child and every scene root is a node.
  std::vector<std::vector<std::size_t>> children(n);
  constexpr std::size_t kNone = std::size_t(-1);
  std::vector<std::size_t> parent(n, kNone);  // the first parent met
  for (std::size_t i = 0; i < n; ++i) {
    const json& o = (*nodes_it)[i];
    const std::string where = F + ": nodes[" + str(i) + "]";
    if (!o.is_object()) return make_error(where + ": not an object");
    auto c = node_list(o, "children", n, where);
    if (!c) return c.error();
    children[i] = std::move(c.value());
    for (std::size_t k : children[i])
      if (parent[k] == kNone) parent[k] = i;
  }
  std::vector<std::vector<std::size_t>> scenes;
  if (scenes_it != root.end())
    for (std::size_t s = 0; s < scenes_it->size(); ++s) {
      const json& o = (*scenes_it)[s];
      const std::string where = F + ": scenes[" + str(s) + "]";
      if (!o.is_object()) return make_error(where + ": not an object");
      auto r = node_list(o, "nodes", n, where);
      if (!r) return r.error();
      scenes.push_back(std::move(r.value()));
    }
  // Depth-first walks in the loader's order (read_scene_graph): the default
  // scene, the other scenes, then the nodes no scene and no parent names.
  // Any node met a second time is a cycle, a second parent, a scene root
  // that is someone's child, or a root listed twice in one scene. A node may
  // be a root of several scenes (glTF 2.0 3.5.2).
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::size_t> listed(n, kNone);  // the last scene that listed it as a root
  auto twice = [&](std::size_t i) {
    return make_error(F + ": nodes[" + str(i) + "]: reached twice (a cycle or two parents)");
  };
  std::vector<std::size_t> stack;
  auto walk = [&](std::size_t start) -> Status {
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      if (seen[i]++) return twice(i);
      for (auto c = children[i].rbegin(); c != children[i].rend(); ++c) stack.push_back(*c);
    }
    return {};
  };
  std::size_t first = 0;
  if (const auto d = root.find("scene"); d != root.end() && d->is_number_unsigned())
    if (d->get<std::uint64_t>() < scenes.size()) first = d->get<std::size_t>();  // as read_scene_graph picks it
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const std::size_t s = k == 0 ? first : (k <= first ? k - 1 : k);
    for (std::size_t r : scenes[s]) {
      // Met before: fine only as a root of an earlier scene (its tree is walked).
      if (seen[r] && (listed[r] == kNone || listed[r] == s)) return twice(r);
      const bool walked = seen[r];
      listed[r] = s;
      if (!walked)
        if (Status st = walk(r); !st) return st;
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!seen[i] && parent[i] == kNone)
      if (Status st = walk(i); !st) return st;
  // What is left lies on or below a cycle (every node has a parent, none is
  // reachable from a parentless node): follow parents onto the cycle and walk
  // from there, which names a node of the cycle.
  for (std::size_t i = 0; i < n; ++i) {
    if (seen[i]) continue;
    // (An unseen node's parent is unseen too: a walk marks whole subtrees.)
    std::vector<std::uint8_t> chased(n, 0);
    std::size_t c = i;
    while (!chased[c] && parent[c] != kNone) chased[c] = 1, c = parent[c];
    if (Status st = walk(c); !st) return st;
    return twice(c);  // not reached: the walk from c comes back to c
  }
  return {};
}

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
  // is no scene), walked depth first. parse_gltf ran check_node_graph on the
  // document this model was read from (same nodes and scenes), so every index
  // is in range and the hierarchy is a forest: the walk meets each node once.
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
  std::vector<std::pair<int, Mat>> stack;
  std::vector<std::uint8_t> seen(m.nodes.size(), 0);  // defence in depth: never loops, never reads out of range
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, identity()});
  while (!stack.empty()) {
    auto [ni, parent] = stack.back();
    stack.pop_back();
    const std::string where = file + ": nodes[" + std::to_string(ni) + "]";
    if (ni < 0 || std::size_t(ni) >= m.nodes.size() || seen[std::size_t(ni)]++)
      return make_error(where + ": out of range or reached twice");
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
