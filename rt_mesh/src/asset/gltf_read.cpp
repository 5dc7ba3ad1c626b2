// Reading: the triangle primitives of a glTF (or an OBJ) and a baked asset's
// extras.rtmesh (docs/DESIGN.md "Asset format").
#include "gltf_internal.h"

#include "rt_mesh/asset/obj.h"
#include "rt_mesh/core/mesh.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace rtm::gltf_io {


/// Every triangle primitive of every mesh, checked and read.
Result<SourceScene> extract_primitives(const fs::path& path, Parsed& parsed) {
  const std::string F = path.string();
  const tinygltf::Model& m = *parsed.model;
  SourceScene scene;
  scene.path = path;
  scene.notes = parsed.notes;
  for (std::size_t mi = 0; mi < m.meshes.size(); ++mi) {
    const tinygltf::Mesh& mesh = m.meshes[mi];
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string where = primitive_where(F, mi, pi);
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES) {
        const char* name = mode_name(mode);
        scene.notes.push_back("mesh " + str(mi) + " primitive " + str(pi) + ": mode " +
                              (name ? std::string(name) : std::to_string(mode)) + " skipped");
        continue;
      }
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) return make_error(where + ": no POSITION attribute");
      const std::string pos_what = where + ": POSITION";
      auto pos_view = accessor_view(m, pos_it->second, pos_what);
      if (!pos_view) return pos_view.error();
      if (auto s = expect_format(m, pos_it->second, pos_what, kFloat, TINYGLTF_TYPE_VEC3); !s) return s.error();
      if (pos_view->count > std::numeric_limits<std::uint32_t>::max())
        return make_error(pos_what + " accessors[" + std::to_string(pos_it->second) + "]: too many vertices");

      SourcePrimitive sp;
      sp.name = "mesh " + str(mi) + (mesh.name.empty() ? "" : " (" + mesh.name + ")") + " primitive " + str(pi);
      sp.gltf_mesh = int(mi);
      sp.gltf_primitive = int(pi);
      const ElementView& pv = pos_view.value();
      sp.mesh.positions.resize(pv.count);
      for (std::size_t i = 0; i < pv.count; ++i) {
        const unsigned char* p = pv.base + i * pv.stride;
        const float x = load<float>(p), y = load<float>(p + 4), z = load<float>(p + 8);
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
          return make_error(pos_what + " accessors[" + std::to_string(pos_it->second) + "]: vertex " + str(i) +
                            " is not finite");
        sp.mesh.positions[i] = {x, y, z};
      }
      const std::size_t nv = pv.count;

      std::vector<std::uint32_t> indices;
      if (prim.indices >= 0) {
        const std::string idx_what = where + ": indices";
        auto idx = read_indices(m, prim.indices, idx_what);
        if (!idx) return idx.error();
        indices = std::move(idx.value());
        for (std::uint32_t v : indices)
          if (v >= nv)
            return make_error(idx_what + " accessors[" + std::to_string(prim.indices) + "]: index " + std::to_string(v) +
                              " out of range (" + str(nv) + " vertices)");
        if (indices.size() % 3 != 0)
          return make_error(idx_what + " accessors[" + std::to_string(prim.indices) + "]: count " +
                            str(indices.size()) + " is not a multiple of 3");
      } else {
        if (nv % 3 != 0)
          return make_error(pos_what + ": non-indexed primitive with " + str(nv) + " vertices (not a multiple of 3)");
        indices.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) indices[i] = std::uint32_t(i);
      }
      sp.mesh.triangles.resize(indices.size() / 3);
      for (std::size_t t = 0; t < sp.mesh.triangles.size(); ++t)
        sp.mesh.triangles[t] = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
      // The attributes the renderer draws and the bake keeps seams of.
      auto attribute = [&](const char* name, std::vector<float>& out, std::initializer_list<int> types,
                           std::size_t width, bool normalized) -> Status {
        const auto it = prim.attributes.find(name);
        if (it == prim.attributes.end()) return {};
        auto r = read_attribute(m, it->second, where + ": " + name, nv, types, width, normalized);
        if (!r) return r.error();
        out = std::move(r.value());
        return {};
      };
      if (auto s = attribute("TEXCOORD_0", sp.texcoords, {TINYGLTF_TYPE_VEC2}, 2, true); !s) return s.error();
      if (auto s = attribute("NORMAL", sp.normals, {TINYGLTF_TYPE_VEC3}, 3, false); !s) return s.error();
      if (auto s = attribute("COLOR_0", sp.colors, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, 4, true); !s)
        return s.error();
      sp.material = prim.material;
      sp.weld = compute_weld(sp.mesh.positions);
      scene.primitives.push_back(std::move(sp));
    }
  }
  if (scene.primitives.empty()) return make_error(F + ": no triangle primitives");
  scene.document = parsed.model;
  return scene;
}


/// Reads one primitive's extras.rtmesh from the JSON document.
Result<BakedMesh> read_rtmesh(const tinygltf::Model& m, const json& prim_json, const SourcePrimitive& sp,
                              const std::string& where) {
  const auto extras = prim_json.find("extras");
  if (extras == prim_json.end() || !extras->is_object() || !extras->contains("rtmesh"))
    return make_error(where + ": not a baked rtmesh asset (no extras.rtmesh)");
  const json& r = (*extras)["rtmesh"];
  const std::string X = where + ": extras.rtmesh";
  if (!r.is_object()) return make_error(X + ": not an object");
  const ExtrasReader rd(m, r, X);
  if (auto s = rd.version(kVersion); !s) return s.error();
  const auto count_it = r.find("chart_count");
  if (count_it == r.end() || !count_it->is_number_integer() || count_it->get<std::int64_t>() < 0 ||
      count_it->get<std::int64_t>() > std::numeric_limits<std::int32_t>::max())
    return make_error(X + ".chart_count: missing or not a non-negative integer");
  const std::size_t n = count_it->get<std::size_t>();

  auto verts = rd.u32s("chart_vertices", false);
  if (!verts) return verts.error();
  auto uv = rd.f32s("chart_uv", false, TINYGLTF_TYPE_VEC2);
  if (!uv) return uv.error();
  auto weights = rd.f32s("chart_weights", false, TINYGLTF_TYPE_SCALAR);
  if (!weights) return weights.error();
  auto boundary = rd.u32s("boundary", false);
  if (!boundary) return boundary.error();
  auto corners = rd.u32s("corners", false);
  if (!corners) return corners.error();
  auto face_chart = rd.u32s("face_chart", !sp.mesh.triangles.empty());
  if (!face_chart) return face_chart.error();

  const std::size_t total = verts->size();
  if (uv->size() != 2 * total)
    return make_error(X + ".chart_uv: " + str(uv->size() / 2) + " entries, chart_vertices has " + str(total));
  if (weights->size() != total)
    return make_error(X + ".chart_weights: " + str(weights->size()) + " entries, chart_vertices has " + str(total));
  auto vert_off = rd.offsets("chart_vertex_offsets", n, total, "chart_vertices");
  if (!vert_off) return vert_off.error();
  auto bnd_off = rd.offsets("boundary_offsets", n, boundary->size(), "boundary");
  if (!bnd_off) return bnd_off.error();

  const std::size_t nv = sp.mesh.positions.size();
  for (std::size_t i = 0; i < total; ++i)
    if ((*verts)[i] >= nv)
      return make_error(X + ".chart_vertices: entry " + str(i) + " = " + std::to_string((*verts)[i]) +
                        " out of range (" + str(nv) + " vertices)");
  for (std::size_t i = 0; i < corners->size(); ++i)
    if ((*corners)[i] >= nv)
      return make_error(X + ".corners: entry " + str(i) + " = " + std::to_string((*corners)[i]) + " out of range (" +
                        str(nv) + " vertices)");
  if (face_chart->size() != sp.mesh.triangles.size())
    return make_error(X + ".face_chart: " + str(face_chart->size()) + " entries for " + str(sp.mesh.triangles.size()) +
                      " triangles");
  for (std::size_t f = 0; f < face_chart->size(); ++f)
    if ((*face_chart)[f] >= n)
      return make_error(X + ".face_chart: entry " + str(f) + " = " + std::to_string((*face_chart)[f]) +
                        " out of range (" + str(n) + " charts)");

  std::vector<std::string> methods(n);
  if (const auto it = r.find("methods"); it != r.end()) {
    if (!it->is_array() || it->size() != n)
      return make_error(X + ".methods: expected an array of chart_count = " + str(n) + " strings");
    for (std::size_t c = 0; c < n; ++c) {
      if (!(*it)[c].is_string()) return make_error(X + ".methods[" + str(c) + "]: not a string");
      methods[c] = (*it)[c].get<std::string>();
    }
  }

  BakedMesh b;
  b.charts.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    BakedChart& ch = b.charts[c];
    const std::size_t v0 = (*vert_off)[c], v1 = (*vert_off)[c + 1];
    const std::size_t b0 = (*bnd_off)[c], b1 = (*bnd_off)[c + 1];
    ch.vertices = slice(*verts, v0, v1);
    ch.uv = slice(*uv, v0, v1, 2);
    ch.weights = slice(*weights, v0, v1);
    ch.boundary = slice(*boundary, b0, b1);
    for (std::size_t k = 0; k < ch.boundary.size(); ++k)
      if (ch.boundary[k] >= ch.vertices.size())
        return make_error(X + ".boundary: entry " + str(b0 + k) + " = " + std::to_string(ch.boundary[k]) +
                          " out of range (chart " + str(c) + " has " + str(ch.vertices.size()) + " vertices)");
    ch.method = std::move(methods[c]);
  }
  b.corners = std::move(corners.value());
  b.face_chart = std::move(face_chart.value());
  // LOD keys: optional, one FLOAT per vertex, each in [0, 1] (the runtime
  // picks a fallback when the asset has none, runtime/keys.h).
  for (const auto& [key, values] : {std::pair{"lod_curvature", &b.lod_curvature}, std::pair{"lod_roi", &b.lod_roi},
                                    std::pair{"lod_subdiv", &b.lod_subdiv},
                                    std::pair{"lod_greedy", &b.lod_greedy}}) {
    auto k = rd.f32s(key, false, TINYGLTF_TYPE_SCALAR);
    if (!k) return k.error();
    if (k->empty()) continue;
    if (k->size() != nv)
      return make_error(X + "." + key + ": " + str(k->size()) + " entries for " + str(nv) + " vertices");
    for (std::size_t v = 0; v < nv; ++v)
      if (!((*k)[v] >= 0.0f && (*k)[v] <= 1.0f))
        return make_error(X + "." + key + ": entry " + str(v) + " = " + std::to_string((*k)[v]) + " not in [0, 1]");
    *values = std::move(k.value());
  }
  // Removal errors: optional, one FLOAT per vertex, finite and >= 0.
  auto e = rd.f32s("lod_error", false, TINYGLTF_TYPE_SCALAR);
  if (!e) return e.error();
  if (!e->empty()) {
    if (e->size() != nv) return make_error(X + ".lod_error: " + str(e->size()) + " entries for " + str(nv) + " vertices");
    for (std::size_t v = 0; v < nv; ++v)
      if (!(std::isfinite((*e)[v]) && (*e)[v] >= 0.0f))
        return make_error(X + ".lod_error: entry " + str(v) + " = " + std::to_string((*e)[v]) + " not finite and >= 0");
    b.lod_error = std::move(e.value());
  }
  // The structure a rebuild relies on (boundary loops on the circle, corners on
  // boundaries, distinct chart vertices): refused here, naming the chart.
  if (Status st = check_baked(b, nv, sp.mesh.triangles.size(), X); !st) return st.error();
  return b;
}

}  // namespace rtm::gltf_io

namespace rtm {

using namespace gltf_io;

Result<SourceScene> load_source(const std::filesystem::path& path, const LoadLimits& limits) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".obj") {
    auto file = read_obj(path);
    if (!file) return file.error();
    SourceScene scene;
    scene.path = path;
    SourcePrimitive sp;
    sp.name = path.filename().string();
    sp.mesh = std::move(file->mesh);
    // Texture coordinates (every corner of every face has one): a vertex keeps
    // its id with the first vt it is used with; each further (v, vt) pair is
    // a new attribute vertex at the end. TEXCOORD_0 is v flipped (glTF's
    // origin is the image's top left, OBJ's its bottom left).
    bool uv = !file->texcoords.empty() && file->triangle_texcoords.size() == sp.mesh.triangles.size();
    for (const auto& t : file->triangle_texcoords)
      for (long vt : t) uv = uv && vt >= 0;
    if (uv) {
      const std::size_t n = sp.mesh.positions.size();
      std::vector<long> first_vt(n, -1);
      std::map<std::pair<std::uint32_t, long>, std::uint32_t> copy;
      sp.texcoords.assign(2 * n, 0.0f);
      for (std::size_t f = 0; f < sp.mesh.triangles.size(); ++f)
        for (std::size_t k = 0; k < 3; ++k) {
          std::uint32_t& v = sp.mesh.triangles[f][k];
          const long vt = file->triangle_texcoords[f][k];
          const float u = file->texcoords[2 * std::size_t(vt)], w = 1.0f - file->texcoords[2 * std::size_t(vt) + 1];
          if (first_vt[v] < 0 || first_vt[v] == vt) {
            first_vt[v] = vt;
            sp.texcoords[2 * v] = u, sp.texcoords[2 * v + 1] = w;
            continue;
          }
          auto [it, fresh] = copy.try_emplace({v, vt}, std::uint32_t(sp.mesh.positions.size()));
          if (fresh) {
            sp.mesh.positions.push_back(sp.mesh.positions[v]);
            sp.texcoords.push_back(u), sp.texcoords.push_back(w);
          }
          v = it->second;
        }
    }
    sp.weld = compute_weld(sp.mesh.positions);
    scene.primitives.push_back(std::move(sp));
    return scene;
  }
  if (!is_gltf_extension(path))
    return make_error(path.string() + ": unknown mesh format '" + ext + "' (expected .obj, .gltf or .glb)");
  auto parsed = parse_gltf(path, limits);
  if (!parsed) return parsed.error();
  return extract_primitives(path, parsed.value());
}


Result<Asset> load_asset(const std::filesystem::path& path, const LoadLimits& limits) {
  if (!is_gltf_extension(path)) return make_error(path.string() + ": not a glTF asset (expected .gltf or .glb)");
  auto parsed = parse_gltf(path, limits);
  if (!parsed) return parsed.error();
  auto scene = extract_primitives(path, parsed.value());
  if (!scene) return scene.error();
  const tinygltf::Model& m = *parsed->model;
  const json& meshes = parsed->root.at("meshes");  // present and aligned (checked in parse_gltf)
  Asset asset;
  asset.path = path;
  for (SourcePrimitive& sp : scene->primitives) {
    const std::string where =
        primitive_where(path.string(), std::size_t(sp.gltf_mesh), std::size_t(sp.gltf_primitive));
    const json& prim_json = meshes.at(std::size_t(sp.gltf_mesh)).at("primitives").at(std::size_t(sp.gltf_primitive));
    auto baked = read_rtmesh(m, prim_json, sp, where);
    if (!baked) return baked.error();

    std::shared_ptr<const MorphMesh> morph;
    const json& rj = prim_json.at("extras").at("rtmesh");  // present (read_rtmesh checked)
    if (rj.contains("morph")) {
      const tinygltf::Primitive& prim =
          m.meshes[std::size_t(sp.gltf_mesh)].primitives[std::size_t(sp.gltf_primitive)];
      auto mm = read_morph(m, rj["morph"], sp, prim, where + ": extras.rtmesh.morph");
      if (!mm) return mm.error();
      morph = std::move(mm.value());
    }
    asset.primitives.push_back(AssetPrimitive{std::move(sp), std::move(baked.value()), std::move(morph)});
  }
  auto graph = read_scene_graph(m, path.string());
  if (!graph) return graph.error();
  asset.graph = std::move(graph.value());
  return asset;
}

Result<Mesh> load_single_mesh(const std::filesystem::path& path, const LoadLimits& limits) {
  auto scene = load_source(path, limits);
  if (!scene) return scene.error();
  if (scene->primitives.size() != 1)
    return make_error(path.string() + ": " + std::to_string(scene->primitives.size()) +
                      " triangle primitives; one is expected");
  return drop_unused_vertices(welded_mesh(scene->primitives[0]));
}

}  // namespace rtm
