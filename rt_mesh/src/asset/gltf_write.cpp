// Writing a baked asset: the input's document (or a new one for OBJ input)
// with extras.rtmesh on every primitive.
#include "gltf_internal.h"

#include "rt_mesh/asset/file_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace rtm::gltf_io {

/// Vertex normals smooth across uv seams: area-weighted over the welded mesh,
/// each attribute vertex taking its position's.
std::vector<Vec3> welded_normals(const SourcePrimitive& sp) {
  const Mesh welded = welded_mesh(sp);
  const std::vector<Vec3> n = vertex_normals(welded.positions, welded.triangles);
  std::vector<Vec3> out(n.size());
  for (std::size_t v = 0; v < n.size(); ++v) out[v] = n[sp.weld.size() == n.size() ? sp.weld[v] : v];
  return out;
}

/// A new document for scenes without one (OBJ input): one mesh with one
/// triangle primitive per scene primitive, POSITION (with min/max), NORMAL,
/// UNSIGNED_INT indices, one node per mesh, one scene.
tinygltf::Model build_model(const SourceScene& scene) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "rtmesh";
  m.buffers.emplace_back();
  BulkWriter w(m, 0);
  tinygltf::Scene s;
  for (const SourcePrimitive& sp : scene.primitives) {
    std::vector<float> pos(sp.mesh.positions.size() * 3);
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < sp.mesh.positions.size(); ++i) {
      const Vec3& p = sp.mesh.positions[i];
      pos[3 * i] = float(p.x), pos[3 * i + 1] = float(p.y), pos[3 * i + 2] = float(p.z);
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], double(pos[3 * i + c]));
        hi[c] = std::max(hi[c], double(pos[3 * i + c]));
      }
    }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = w.f32(pos, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    m.accessors.back().minValues = lo;
    m.accessors.back().maxValues = hi;
    prim.attributes["NORMAL"] = w.f32(flat3(welded_normals(sp)), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (sp.texcoords.size() == 2 * sp.mesh.positions.size())  // an OBJ's vt
      prim.attributes["TEXCOORD_0"] = w.f32(sp.texcoords, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER);
    std::vector<std::uint32_t> idx;
    idx.reserve(sp.mesh.triangles.size() * 3);
    for (const Tri& t : sp.mesh.triangles) idx.insert(idx.end(), t.begin(), t.end());
    prim.indices = w.u32(idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Mesh mesh;
    mesh.name = sp.name;
    mesh.primitives.push_back(std::move(prim));
    m.meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.mesh = int(m.meshes.size() - 1);
    m.nodes.push_back(std::move(node));
    s.nodes.push_back(int(m.nodes.size() - 1));
  }
  m.scenes.push_back(std::move(s));
  m.defaultScene = 0;
  return m;
}


/// A primitive whose vertices --repair split (SourcePrimitive::source_vertex):
/// every attribute and morph-target accessor gathered through the map (each
/// new vertex a copy of its input vertex, whatever the attribute: texcoords,
/// normals, colours, joints, weights, tangents), POSITION with min/max, and
/// new UNSIGNED_INT indices.
Status rewrite_vertices(tinygltf::Model& m, BulkWriter& w, tinygltf::Primitive& prim, const SourcePrimitive& sp,
                        const std::string& file) {
  const std::vector<std::uint32_t>& src = sp.source_vertex;
  auto gather = [&](int accessor, const std::string& what, bool position) -> Result<int> {
    auto view = accessor_view(m, accessor, file + ": " + sp.name + ": " + what);
    if (!view) return view.error();
    const ElementView e = view.value();
    const std::size_t elem = component_size(e.component) * e.components;
    const std::size_t stride = (elem + 3) / 4 * 4;  // vertex attributes are 4-byte aligned
    std::vector<unsigned char> bytes(stride * src.size(), 0);
    for (std::size_t v = 0; v < src.size(); ++v) {
      if (src[v] >= e.count)
        return make_error(file + ": " + sp.name + ": " + what + ": vertex " + str(src[v]) + " out of range");
      std::memcpy(bytes.data() + v * stride, e.base + src[v] * e.stride, elem);
    }
    const tinygltf::Accessor old = m.accessors[std::size_t(accessor)];
    const int a = w.add(bytes.data(), bytes.size(), src.size(), old.componentType, old.type, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (stride != elem) m.bufferViews.back().byteStride = stride;
    tinygltf::Accessor& na = m.accessors[std::size_t(a)];
    na.normalized = old.normalized;
    na.name = old.name;
    if (position || !old.minValues.empty()) {
      // min/max of the gathered floats (POSITION requires them).
      if (old.componentType == kFloat) {
        na.minValues.assign(e.components, std::numeric_limits<double>::infinity());
        na.maxValues.assign(e.components, -std::numeric_limits<double>::infinity());
        for (std::size_t v = 0; v < src.size(); ++v)
          for (std::size_t c = 0; c < e.components; ++c) {
            const double x = load<float>(bytes.data() + v * stride + 4 * c);
            na.minValues[c] = std::min(na.minValues[c], x), na.maxValues[c] = std::max(na.maxValues[c], x);
          }
      } else {
        na.minValues = old.minValues, na.maxValues = old.maxValues;
      }
    }
    return a;
  };
  for (auto& [name, accessor] : prim.attributes) {
    auto a = gather(accessor, name, name == "POSITION");
    if (!a) return a.error();
    accessor = *a;
  }
  for (std::size_t t = 0; t < prim.targets.size(); ++t)
    for (auto& [name, accessor] : prim.targets[t]) {
      auto a = gather(accessor, "targets[" + str(t) + "]." + name, false);
      if (!a) return a.error();
      accessor = *a;
    }
  std::vector<std::uint32_t> idx;
  idx.reserve(sp.mesh.triangles.size() * 3);
  for (const Tri& t : sp.mesh.triangles) idx.insert(idx.end(), t.begin(), t.end());
  prim.indices = w.u32(idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  return {};
}

tinygltf::Value rtmesh_extras(BulkWriter& w, const BakedMesh& b) {
  const auto& c = b.charts;
  const std::vector<std::uint32_t> verts = concat(c, &BakedChart::vertices), bnd = concat(c, &BakedChart::boundary);
  const std::vector<float> uv = concat(c, &BakedChart::uv), weights = concat(c, &BakedChart::weights);
  const std::vector<std::uint32_t> vert_off = prefix_offsets(c, &BakedChart::vertices);
  const std::vector<std::uint32_t> bnd_off = prefix_offsets(c, &BakedChart::boundary);
  tinygltf::Value::Array methods;
  for (const BakedChart& chart : c) methods.emplace_back(chart.method);
  tinygltf::Value::Object o;
  o["version"] = tinygltf::Value(kVersion);
  o["chart_count"] = tinygltf::Value(int(b.charts.size()));
  o["chart_vertex_offsets"] = tinygltf::Value(w.u32(vert_off));
  // glTF accessors need count >= 1: empty arrays are left out (and read as empty).
  if (!verts.empty()) {
    o["chart_vertices"] = tinygltf::Value(w.u32(verts));
    o["chart_uv"] = tinygltf::Value(w.f32(uv, TINYGLTF_TYPE_VEC2));
    o["chart_weights"] = tinygltf::Value(w.f32(weights, TINYGLTF_TYPE_SCALAR));
  }
  o["boundary_offsets"] = tinygltf::Value(w.u32(bnd_off));
  if (!bnd.empty()) o["boundary"] = tinygltf::Value(w.u32(bnd));
  if (!b.corners.empty()) o["corners"] = tinygltf::Value(w.u32(b.corners));
  if (!b.face_chart.empty()) o["face_chart"] = tinygltf::Value(w.u32(b.face_chart));
  // Per-vertex LOD keys (FLOAT SCALAR, one per vertex), each only when present.
  for (const auto& [key, values] : {std::pair{"lod_curvature", &b.lod_curvature}, std::pair{"lod_roi", &b.lod_roi},
                                    std::pair{"lod_subdiv", &b.lod_subdiv},
                                    std::pair{"lod_greedy", &b.lod_greedy}})
    if (!values->empty()) o[key] = tinygltf::Value(w.f32(*values, TINYGLTF_TYPE_SCALAR));
  if (!b.lod_error.empty()) o["lod_error"] = tinygltf::Value(w.f32(b.lod_error, TINYGLTF_TYPE_SCALAR));
  o["methods"] = tinygltf::Value(std::move(methods));
  return tinygltf::Value(std::move(o));
}


bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace rtm::gltf_io

namespace rtm {

using namespace gltf_io;

namespace {

Status write_asset_impl(const SourceScene& scene, std::span<const BakedMesh> baked,
                               const std::filesystem::path& out, const MorphMesh* morph) {
  const std::string O = out.string();
  const std::string ext = lower(out.extension().string());
  if (ext != ".gltf" && ext != ".glb") return make_error(O + ": output must end in .gltf or .glb");
  const bool binary = ext == ".glb";
  if (!scene.path.empty() && same_file(out, scene.path))
    return make_error(O + ": refusing to overwrite the input file");
  if (baked.size() != scene.primitives.size())
    return make_error(O + ": " + str(baked.size()) + " baked meshes for " + str(scene.primitives.size()) +
                      " primitives");
  for (std::size_t i = 0; i < baked.size(); ++i)
    if (auto s = check_baked(baked[i], scene.primitives[i].mesh.positions.size(),
                             scene.primitives[i].mesh.triangles.size(),
                             O + ": primitive " + str(i) + " (" + scene.primitives[i].name + ")");
        !s)
      return s;

  tinygltf::Model m;
  std::vector<std::pair<int, int>> where(scene.primitives.size());
  if (scene.document) {
    m = *std::static_pointer_cast<const tinygltf::Model>(scene.document);
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
      const SourcePrimitive& sp = scene.primitives[i];
      const std::string w = O + ": primitive " + str(i) + " (" + sp.name + ")";
      if (sp.gltf_mesh < 0 || std::size_t(sp.gltf_mesh) >= m.meshes.size() || sp.gltf_primitive < 0 ||
          std::size_t(sp.gltf_primitive) >= m.meshes[std::size_t(sp.gltf_mesh)].primitives.size())
        return make_error(w + ": not in the source document");
      const tinygltf::Primitive& prim = m.meshes[std::size_t(sp.gltf_mesh)].primitives[std::size_t(sp.gltf_primitive)];
      const auto pos = prim.attributes.find("POSITION");
      // A repaired primitive's vertices are rebuilt from the document through source_vertex.
      const std::size_t expected = sp.source_vertex.empty() ? sp.mesh.positions.size() : 0;
      if (pos == prim.attributes.end() || pos->second < 0 || std::size_t(pos->second) >= m.accessors.size() ||
          (expected && m.accessors[std::size_t(pos->second)].count != expected))
        return make_error(w + ": does not match the source document's POSITION");
      if (prim.extras.Type() != tinygltf::NULL_TYPE && !prim.extras.IsObject())
        return make_error(w + ": extras is not an object");
      where[i] = {sp.gltf_mesh, sp.gltf_primitive};
    }
  } else {
    m = build_model(scene);
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) where[i] = {int(i), 0};
  }

  // One buffer holds all rtmesh data: for .glb the binary chunk (buffers[0],
  // the original data first), for .gltf a new embedded buffer.
  int target = 0;
  if (binary) {
    // A GLB has one binary chunk and should hold no data: URIs (the
    // validator warns): every buffer is merged into buffers[0], and images
    // outside buffer views move into it too.
    if (m.buffers.empty()) m.buffers.emplace_back();
    std::vector<std::size_t> base(m.buffers.size(), 0);
    std::vector<unsigned char>& d0 = m.buffers[0].data;
    for (std::size_t i = 1; i < m.buffers.size(); ++i) {
      while (d0.size() % 4 != 0) d0.push_back(0);
      base[i] = d0.size();
      d0.insert(d0.end(), m.buffers[i].data.begin(), m.buffers[i].data.end());
    }
    for (tinygltf::BufferView& v : m.bufferViews) {
      v.byteOffset += base[std::size_t(v.buffer)];
      v.buffer = 0;
    }
    m.buffers.resize(1);
    m.buffers[0].uri.clear();  // its data is in memory: it becomes the BIN chunk
    for (tinygltf::Image& im : m.images) {
      if (im.bufferView >= 0 || im.image.empty()) continue;
      while (d0.size() % 4 != 0) d0.push_back(0);
      tinygltf::BufferView v;
      v.buffer = 0;
      v.byteOffset = d0.size();
      v.byteLength = im.image.size();
      d0.insert(d0.end(), im.image.begin(), im.image.end());
      m.bufferViews.push_back(std::move(v));
      im.bufferView = int(m.bufferViews.size() - 1);
      if (im.mimeType.empty()) im.mimeType = sniff_mime(im.image.data(), im.image.size());
      im.uri.clear();
      im.image.clear();
    }
  } else {
    tinygltf::Buffer b;
    b.name = "rtmesh";
    m.buffers.push_back(std::move(b));
    target = int(m.buffers.size() - 1);
  }
  BulkWriter w(m, target);
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    tinygltf::Primitive& prim = m.meshes[std::size_t(where[i].first)].primitives[std::size_t(where[i].second)];
    if (!scene.primitives[i].source_vertex.empty() && scene.document)
      if (Status s = rewrite_vertices(m, w, prim, scene.primitives[i], O); !s) return s;
    // A glTF primitive without NORMAL stays without: viewers draw it with flat
    // normals (glTF 2.0, 3.7.2.1), and so does the rtmesh renderer.
    tinygltf::Value::Object extras;
    if (prim.extras.IsObject())
      for (const std::string& k : prim.extras.Keys()) extras[k] = prim.extras.Get(k);
    extras["rtmesh"] = rtmesh_extras(w, baked[i]);
    if (morph) {
      tinygltf::Value::Object rt = extras["rtmesh"].Get<tinygltf::Value::Object>();
      rt["morph"] = morph_extras(w, *morph, m, prim, std::size_t(where[i].first));
      extras["rtmesh"] = tinygltf::Value(std::move(rt));
    }
    prim.extras = tinygltf::Value(std::move(extras));
  }
  w.pad();
  if (binary && m.buffers[0].data.size() > std::numeric_limits<std::uint32_t>::max() - (1u << 20))
    return make_error(O + ": the binary chunk would exceed 4 GiB");

  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(&embed_image, nullptr);
  bool ok = false;
  try {
    ok = writer.WriteGltfSceneToStream(&m, os, /*prettyPrint=*/!binary, binary);
  } catch (const std::exception& e) {
    return make_error(O + ": " + one_line(e.what()));
  }
  if (!ok || !os) return make_error(O + ": serialization failed");
  return write_file_atomically(out, os.str());
}

}  // namespace

Status write_asset(const SourceScene& scene, std::span<const BakedMesh> baked, const std::filesystem::path& out) {
  return write_asset_impl(scene, baked, out, nullptr);
}

Status write_morph_asset(const MorphMesh& morph, const std::filesystem::path& out) {
  if (auto s = check_morph(morph, out.string()); !s) return s;
  SourceScene scene;
  SourcePrimitive sp;
  sp.name = "morph";
  sp.mesh.positions = morph.position0;
  sp.mesh.triangles = morph.source_triangles;
  weld_identity(sp);  // union vertices are distinct on purpose
  scene.primitives.push_back(std::move(sp));
  const BakedMesh baked = morph_source_baked(morph);
  return write_asset_impl(scene, std::span<const BakedMesh>(&baked, 1), out, &morph);
}

}  // namespace rtm
