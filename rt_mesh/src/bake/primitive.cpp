// The whole bake of one primitive (bake/primitive.h).
#include "rt_mesh/bake/primitive.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <optional>
#include <chrono>
#include <unordered_map>
#include <span>

#include "rt_mesh/bake/lod_error.h"
#include "rt_mesh/bake/lod_keys.h"
#include "rt_mesh/bake/subdiv.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"

namespace rtm {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Per face side of `welded` (the primitive's triangles in welded ids): 1
/// where the faces on the two sides of the edge use different attribute
/// vertices (attribute_weld) at either end — a uv, normal or colour seam.
std::vector<std::uint8_t> seam_sides(const SourcePrimitive& p, std::span<const std::uint32_t> aw, const Mesh& welded) {
  const std::size_t F = welded.triangles.size();
  std::vector<std::uint8_t> cut(3 * F, 0);
  const EdgeTable edges(welded.triangles);
  auto attr_at = [&](std::uint32_t f, std::uint32_t w) {
    for (std::size_t k = 0; k < 3; ++k)
      if (welded.triangles[f][k] == w) return aw[p.mesh.triangles[f][k]];
    return UINT32_MAX;
  };
  for (std::uint32_t f = 0; f < F; ++f) {
    const auto nb = edges.face_neighbours(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t g = nb[k];
      if (g == EdgeTable::npos) continue;
      const std::uint32_t a = welded.triangles[f][k], b = welded.triangles[f][(k + 1) % 3];
      cut[3 * f + k] = attr_at(f, a) != attr_at(g, a) || attr_at(f, b) != attr_at(g, b);
    }
  }
  return cut;
}

/// Face sides on an edge whose dihedral angle (between the two faces'
/// normals) exceeds `degrees`: creases, cut like seams so that chart borders
/// follow them and no coarse triangle cuts across one. O(F).
std::vector<std::uint8_t> crease_sides(const Mesh& mesh, double degrees) {
  const std::size_t F = mesh.triangles.size();
  std::vector<std::uint8_t> cut(3 * F, 0);
  std::vector<Vec3> normal(F);
  for (std::size_t f = 0; f < F; ++f) {
    const Tri& t = mesh.triangles[f];
    const Vec3 n = cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = std::sqrt(dot(n, n));
    normal[f] = len > 0 ? n * (1.0 / len) : Vec3{0, 0, 0};
  }
  const double limit = std::cos(degrees * std::numbers::pi / 180.0);
  const EdgeTable edges(mesh.triangles);
  for (std::uint32_t f = 0; f < F; ++f) {
    const auto nb = edges.face_neighbours(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t g = nb[k];
      if (g == EdgeTable::npos) continue;
      const double c = dot(normal[f], normal[g]);
      cut[3 * f + k] = c < limit;  // a degenerate face (zero normal) counts as a crease
    }
  }
  return cut;
}

/// Moves a bake of the welded mesh onto the primitive's attribute vertices:
/// each chart vertex becomes the attribute vertex its chart's faces use (one
/// per chart: no chart crosses a seam), corners list every attribute vertex
/// of a welded corner, and keys and errors are copied from the welded vertex
/// to each of its attribute vertices, so both sides of a seam keep and drop
/// the same positions. O(F + V).
/// Per chart, per chart vertex (a welded id), the attribute vertex its
/// chart's faces use there (`aw`: attribute_weld; empty = the welded id
/// itself). One per chart, since no chart crosses a seam; errors name the
/// chart when one does, or a chart vertex in none of its faces. O(F + V).
Result<std::vector<std::vector<std::uint32_t>>> chart_attribute_vertices(const SourcePrimitive& p,
                                                                         std::span<const std::uint32_t> aw,
                                                                         const BakedMesh& b) {
  const std::size_t n = p.mesh.positions.size();
  auto welded = [&](std::uint32_t raw) { return p.weld.size() == n ? p.weld[raw] : raw; };
  std::vector<std::vector<std::uint32_t>> faces(b.charts.size());
  for (std::uint32_t f = 0; f < b.face_chart.size(); ++f) faces[b.face_chart[f]].push_back(f);
  std::vector<std::uint32_t> attr_of(n, UINT32_MAX);  // welded id -> attribute id, per chart (reset after)
  std::vector<std::vector<std::uint32_t>> out(b.charts.size());
  for (std::size_t c = 0; c < b.charts.size(); ++c) {
    for (std::uint32_t f : faces[c])
      for (std::size_t k = 0; k < 3; ++k) {
        const std::uint32_t raw = p.mesh.triangles[f][k], w = welded(raw), a = aw.empty() ? w : aw[raw];
        if (attr_of[w] == UINT32_MAX)
          attr_of[w] = a;
        else if (attr_of[w] != a)
          return make_error("chart " + std::to_string(c) + ": vertex " + std::to_string(w) +
                            " has two attribute vertices in the chart (a seam inside it)");
      }
    for (std::uint32_t w : b.charts[c].vertices) {
      if (w >= n || attr_of[w] == UINT32_MAX)
        return make_error("chart " + std::to_string(c) + ": vertex " + std::to_string(w) + " is in none of its faces");
      out[c].push_back(attr_of[w]);
    }
    for (std::uint32_t f : faces[c])
      for (std::size_t k = 0; k < 3; ++k) attr_of[welded(p.mesh.triangles[f][k])] = UINT32_MAX;
  }
  return out;
}

Status split_seams(const SourcePrimitive& p, std::span<const std::uint32_t> aw, BakedMesh& b) {
  const std::size_t n = p.mesh.positions.size();
  const auto& weld = p.weld;
  auto attribute_vertices = chart_attribute_vertices(p, aw, b);
  if (!attribute_vertices) return attribute_vertices.error();
  std::vector<std::vector<std::uint32_t>> copies(n);  // welded id -> its attribute ids in charts
  for (std::size_t c = 0; c < b.charts.size(); ++c)
    for (std::size_t i = 0; i < b.charts[c].vertices.size(); ++i) {
      const std::uint32_t w = b.charts[c].vertices[i], v = (*attribute_vertices)[c][i];
      b.charts[c].vertices[i] = v;
      if (std::find(copies[w].begin(), copies[w].end(), v) == copies[w].end()) copies[w].push_back(v);
    }
  std::vector<std::uint32_t> corners;
  for (std::uint32_t w : b.corners)
    for (std::uint32_t a : copies[w]) corners.push_back(a);
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  b.corners = std::move(corners);
  for (LodKeys* k : {&b.lod_curvature, &b.lod_roi, &b.lod_subdiv, &b.lod_greedy, &b.lod_error})
    if (k->size() == n)
      for (std::size_t v = 0; v < n; ++v) (*k)[v] = (*k)[weld[v]];
  return {};
}

/// The attributes the removal order's price counts (PrimitiveBakeOptions
/// uv_weight, normal_weight): per chart vertex its attribute vertex (the one
/// its chart's faces use, as split_seams() finds it), values times their
/// weights. Empty (stride 0) when the primitive
/// has neither attribute per vertex. O(F + V).
RemovalAttributes removal_attributes(const SourcePrimitive& p, std::span<const std::uint32_t> aw, const Mesh& mesh,
                                     const BakedMesh& b, double uv_weight, double normal_weight) {
  RemovalAttributes out;
  const std::size_t n = p.mesh.positions.size();
  const bool uv = uv_weight > 0 && n > 0 && p.texcoords.size() == 2 * n;
  const bool normal = normal_weight > 0 && n > 0 && p.normals.size() == 3 * n;
  if ((!uv && !normal) || mesh.positions.size() != n || p.mesh.triangles.size() != b.face_chart.size() ||
      mesh.triangles.size() != b.face_chart.size())
    return out;
  out.stride = (uv ? 2 : 0) + (normal ? 3 : 0);
  out.values.reserve(n * out.stride);
  for (std::size_t v = 0; v < n; ++v) {
    if (uv)
      for (int k = 0; k < 2; ++k) out.values.push_back(float(p.texcoords[2 * v + k] * uv_weight));
    if (normal)
      for (int k = 0; k < 3; ++k) out.values.push_back(float(p.normals[3 * v + k] * normal_weight));
  }
  auto chart_vertices = chart_attribute_vertices(p, aw, b);
  if (!chart_vertices) return {};  // split_seams() names the problem
  out.chart_vertices = std::move(chart_vertices).value();
  return out;
}

/// The running maximum of removal costs over `vertices` in their removal
/// order, read where 50, 75 and 90 % of them are gone (the levels lod_bench
/// measures), summed; vertices never removed are never gone.
double lod_score(std::span<const std::uint32_t> vertices, const RemovalOrder& order) {
  std::vector<std::pair<float, float>> removed;  // (key, cost)
  for (std::uint32_t v : vertices)
    if (order.cost[v] != FLT_MAX) removed.push_back({order.keys[v], order.cost[v]});
  std::sort(removed.begin(), removed.end());
  double running = 0, score = 0;
  std::size_t at = 0;
  for (double f : {0.5, 0.75, 0.9}) {
    const std::size_t upto = std::min(removed.size(), std::size_t(f * double(vertices.size())));
    for (; at < upto; ++at) running = std::max(running, double(removed[at].second));
    score += running;
  }
  return score;
}

/// PrimitiveBakeOptions::choose_parameterization: the mesh baked again with
/// the other edge weighting; where the charts are the same (no split went
/// differently), a third bake takes per chart the map whose removal order
/// scores lower on the chart's interior vertices (their error curve's
/// area; 2 % hysteresis towards the asked one). Of the three, the one whose
/// whole removal order scores lowest (lod_score) is kept in `b`, its order in
/// `order` (left empty when the charts differ: nothing was compared). Returns
/// how many of its charts have cotangent weights.
Result<std::size_t> choose_parameterization(const Mesh& mesh, const BakeOptions& options,
                                            const RemovalAttributes& attributes, BakedMesh& b, ThreadPool& pool,
                                            std::optional<RemovalOrder>& order) {
  BakeOptions other = options;
  const bool asked_cotan = options.parameterization == EdgeWeighting::cotan_clamped;
  other.parameterization = asked_cotan ? EdgeWeighting::uniform : EdgeWeighting::cotan_clamped;
  other.progress = {};
  auto b2 = bake_mesh(mesh, other, nullptr, &pool);
  const std::size_t asked_count = asked_cotan ? b.charts.size() : 0;
  if (!b2 || b2->charts.size() != b.charts.size() || b2->face_chart != b.face_chart) return asked_count;
  for (std::size_t c = 0; c < b.charts.size(); ++c)
    if (b2->charts[c].vertices != b.charts[c].vertices) return asked_count;
  auto first = removal_order(mesh, b, &pool, &attributes);
  if (!first) return first.error();
  auto second = removal_order(mesh, *b2, &pool, &attributes);
  if (!second) return second.error();
  BakedMesh mixed = b;
  std::size_t switched = 0;
  for (std::size_t c = 0; c < b.charts.size(); ++c) {
    std::vector<std::uint8_t> boundary(b.charts[c].vertices.size(), 0);
    for (std::uint32_t i : b.charts[c].boundary) boundary[i] = 1;
    std::vector<std::uint32_t> interior;
    for (std::size_t i = 0; i < boundary.size(); ++i)
      if (!boundary[i]) interior.push_back(b.charts[c].vertices[i]);
    if (lod_score(interior, *second) < 0.98 * lod_score(interior, *first)) mixed.charts[c] = b2->charts[c], ++switched;
  }
  std::vector<std::uint32_t> all;  // every chart vertex once
  for (const BakedChart& ch : b.charts) all.insert(all.end(), ch.vertices.begin(), ch.vertices.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  double best = lod_score(all, *first);
  std::size_t cotan = asked_count;
  BakedMesh* keep = nullptr;
  RemovalOrder* kept_order = &*first;
  if (const double s = lod_score(all, *second); s < best)
    best = s, keep = &*b2, kept_order = &*second, cotan = b.charts.size() - asked_count;
  Result<RemovalOrder> third = RemovalOrder{};
  if (switched > 0 && switched < b.charts.size()) {
    third = removal_order(mesh, mixed, &pool, &attributes);
    if (!third) return third.error();
    if (lod_score(all, *third) < best)
      keep = &mixed, kept_order = &*third, cotan = asked_cotan ? b.charts.size() - switched : switched;
  }
  if (keep) b = std::move(*keep);
  order = std::move(*kept_order);
  return cotan;
}

/// A glTF primitive after repair_manifold() of its welded mesh: new attribute
/// vertices, one per (repaired vertex, input attribute vertex) pair its faces
/// use, copying that input vertex's attributes (source_vertex records it for
/// the writer); triangles as repaired; weld = the repaired vertex.
void repair_attributes(SourcePrimitive& p, const Repaired& r) {
  const std::vector<std::uint32_t> old_weld = p.weld;
  const Mesh old = p.mesh;
  const std::vector<float> tex = p.texcoords, nor = p.normals, col = p.colors;
  const std::vector<std::uint32_t> old_source = p.source_vertex;
  std::unordered_map<std::uint64_t, std::uint32_t> id;  // (repaired vertex, input vertex) -> new
  std::vector<std::uint32_t> first_of(r.mesh.positions.size(), UINT32_MAX);
  p.mesh.positions.clear();
  p.mesh.triangles.clear();
  p.texcoords.clear(), p.normals.clear(), p.colors.clear();
  p.source_vertex.clear();
  p.weld.clear();
  auto copy = [](const std::vector<float>& from, std::vector<float>& to, std::size_t w, std::size_t n, std::uint32_t a) {
    if (from.size() == w * n) to.insert(to.end(), from.begin() + std::ptrdiff_t(w * a), from.begin() + std::ptrdiff_t(w * a + w));
  };
  const std::size_t n = old.positions.size();
  for (std::size_t f2 = 0; f2 < r.mesh.triangles.size(); ++f2) {
    const Tri& in = old.triangles[r.face_source[f2]];
    Tri t{};
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t o = r.mesh.triangles[f2][k], w = r.source[o];
      std::uint32_t a = in[0];
      for (std::uint32_t x : in)
        if (old_weld[x] == w) a = x;
      const std::uint64_t key = (std::uint64_t(o) << 32) | a;
      auto [it, fresh] = id.try_emplace(key, std::uint32_t(p.mesh.positions.size()));
      if (fresh) {
        p.mesh.positions.push_back(old.positions[a]);
        copy(tex, p.texcoords, 2, n, a), copy(nor, p.normals, 3, n, a), copy(col, p.colors, 4, n, a);
        p.source_vertex.push_back(old_source.size() == n ? old_source[a] : a);
        if (first_of[o] == UINT32_MAX) first_of[o] = it->second;
        p.weld.push_back(first_of[o]);
      }
      t[k] = it->second;
    }
    p.mesh.triangles.push_back(t);
  }
}

}  // namespace

Result<BakedMesh> bake_primitive(SourcePrimitive& primitive, const PrimitiveBakeOptions& options,
                                 PrimitiveBakeReport* report) {
  PrimitiveBakeReport local;
  PrimitiveBakeReport& rep = report ? *report : local;
  rep = {};
  auto stage = [&](const char* name) {
    if (options.bake.progress) options.bake.progress({name, 0, 0});
  };
  ThreadPool pool;  // subdivision, charts, keys and the removal order in parallel
  stage("weld");
  const auto t_weld = Clock::now();
  Mesh mesh = welded_mesh(primitive);
  const bool manifold = !options.repair || check_manifold(mesh, true);
  rep.weld_seconds = since(t_weld);
  if (!manifold) {
    stage("repair");
    const auto t = Clock::now();
    auto r = repair_manifold(mesh);
    if (!r) return r.error();
    if (primitive.gltf_mesh >= 0) {
      // glTF: every (topological vertex, input attribute vertex) pair the
      // repaired faces use becomes an attribute vertex with all of the input
      // vertex's attributes; the weld follows the repaired topology.
      repair_attributes(primitive, *r);
      mesh = welded_mesh(primitive);
    } else {
      // Split copies become new attribute vertices of the primitive.
      primitive.mesh.positions = r->mesh.positions;
      primitive.mesh.triangles = r->mesh.triangles;
      weld_identity(primitive);
      mesh = std::move(r->mesh);
    }
    rep.repaired = true;
    rep.split_vertices = r->split_vertices, rep.dropped_faces = r->dropped_faces, rep.flipped_faces = r->flipped_faces;
    rep.repair_seconds = since(t);
  }
  // Seams: where the attribute vertices differ across an edge, charts are cut.
  std::vector<std::uint32_t> aw;
  if (primitive.weld.size() == primitive.mesh.positions.size()) {
    aw = attribute_weld(primitive);
    if (aw == primitive.weld) aw.clear();  // no seams: welded ids are the attribute ids
  }
  LodKeys subdiv_keys;
  if (options.subdiv > 0) {
    if (primitive.gltf_mesh >= 0) return make_error("--subdiv is supported for .obj input only (it adds vertices)");
    stage("subdivision");
    const auto t = Clock::now();
    auto r = loop_subdivide(mesh, options.subdiv, &pool);
    if (!r) return r.error();
    // The refined limit mesh replaces the primitive (new attribute vertices).
    primitive.mesh = r->mesh;
    weld_identity(primitive);
    mesh = std::move(r->mesh);
    subdiv_keys = std::move(r->keys);
    rep.subdiv_seconds = since(t);
  }
  BakeOptions bake_options = options.bake;
  if (!aw.empty()) {
    if (options.subdiv > 0) aw.clear();
    else bake_options.charts.cut_sides = seam_sides(primitive, aw, mesh);
  }
  for (std::uint8_t c : bake_options.charts.cut_sides) rep.seam_sides += c;
  if (options.crease_degrees > 0) {
    const std::vector<std::uint8_t> crease = crease_sides(mesh, options.crease_degrees);
    auto& cut = bake_options.charts.cut_sides;
    if (cut.empty()) cut.assign(crease.size(), 0);
    for (std::size_t i = 0; i < crease.size(); ++i) {
      rep.crease_sides += crease[i] && !cut[i];
      cut[i] = cut[i] || crease[i];
    }
  }
  auto b = bake_mesh(mesh, bake_options, &rep.bake, &pool);
  if (!b) return b.error();
  // Not after subdivision (new vertices) or an OBJ repair (its split copies
  // have no attributes of their own).
  const RemovalAttributes attributes =
      options.subdiv > 0 || (rep.repaired && primitive.gltf_mesh < 0)
          ? RemovalAttributes{}
          : removal_attributes(primitive, aw, mesh, *b, options.uv_weight, options.normal_weight);
  std::optional<RemovalOrder> chosen_order;  // the choice's order of the bake it kept
  if (options.choose_parameterization) {
    stage("parameterization choice");
    const auto tc = Clock::now();
    if (auto s = choose_parameterization(mesh, bake_options, attributes, *b, pool, chosen_order); !s) return s.error();
    else rep.cotan_charts = *s;
    rep.choice_seconds = since(tc);
  }
  // LOD keys, made crack-free for this bake's charts (charts in parallel).
  stage("lod keys");
  auto tk = Clock::now();
  auto protect = [&](LodKeys& keys) {
    rep.lod_keys_seconds += since(tk);
    stage("key protection");
    const auto tp = Clock::now();
    protect_keys(*b, keys, {}, mesh.triangles, &pool);
    rep.protect_seconds += since(tp);
    tk = Clock::now();
  };
  b->lod_curvature = curvature_keys(mesh);
  protect(b->lod_curvature);
  if (!options.roi.empty()) {
    auto k = roi_keys(mesh, options.roi);
    if (!k) return k.error();
    b->lod_roi = std::move(k.value());
    protect(b->lod_roi);
  }
  if (!subdiv_keys.empty()) {
    b->lod_subdiv = std::move(subdiv_keys);
    protect(b->lod_subdiv);
  }
  rep.lod_keys_seconds += since(tk);
  // The error-driven removal order and its per-vertex errors.
  stage("removal order");
  const auto tg = Clock::now();
  // (The removal order depends on the charts and attributes only, not on the keys.)
  auto order = chosen_order ? Result<RemovalOrder>(std::move(*chosen_order)) : removal_order(mesh, *b, &pool, &attributes);
  if (!order) return order.error();
  b->lod_greedy = std::move(order->keys);
  b->lod_error = std::move(order->error);
  rep.greedy_removed = order->removed, rep.greedy_kept = order->kept;
  rep.lod_greedy_seconds = since(tg);
  if (!aw.empty()) {
    if (Status s = split_seams(primitive, aw, *b); !s) return s.error();
  }
  const std::vector<std::uint8_t> used = used_vertices(mesh);
  for (std::uint8_t u : used) rep.vertices += u;
  rep.triangles = mesh.triangles.size();
  return b;
}

std::size_t keep_shared_positions(std::span<const SourcePrimitive> primitives, std::span<BakedMesh> baked) {
  std::size_t added = 0;
  const std::size_t P = std::min(primitives.size(), baked.size());
  std::vector<std::uint8_t> done(P, 0);
  for (std::size_t i = 0; i < P; ++i) {
    if (done[i] || primitives[i].gltf_mesh < 0) continue;
    std::vector<std::size_t> group;
    for (std::size_t j = i; j < P; ++j)
      if (primitives[j].gltf_mesh == primitives[i].gltf_mesh) group.push_back(j), done[j] = 1;
    if (group.size() < 2) continue;
    // Only chart boundary vertices: a material boundary is a mesh boundary of
    // both primitives. Equal positions across the group by compute_weld().
    struct Entry {
      std::size_t primitive;
      std::uint32_t vertex;
    };
    std::vector<Entry> entries;
    std::vector<Vec3> positions;
    for (std::size_t j : group)
      for (const BakedChart& c : baked[j].charts)
        for (std::uint32_t k : c.boundary) {
          entries.push_back({j, c.vertices[k]});
          positions.push_back(primitives[j].mesh.positions[c.vertices[k]]);
        }
    const std::vector<std::uint32_t> rep = compute_weld(positions);
    std::vector<std::size_t> owner(positions.size(), SIZE_MAX - 1);  // per representative: its primitive, or SIZE_MAX
    for (std::size_t e = 0; e < entries.size(); ++e) {
      std::size_t& o = owner[rep[e]];
      o = o == SIZE_MAX - 1 || o == entries[e].primitive ? entries[e].primitive : SIZE_MAX;
    }
    std::vector<std::vector<std::uint32_t>> corners(P);
    for (std::size_t j : group) corners[j] = baked[j].corners;
    for (std::size_t e = 0; e < entries.size(); ++e)
      if (owner[rep[e]] == SIZE_MAX) corners[entries[e].primitive].push_back(entries[e].vertex);
    for (std::size_t j : group) {
      std::sort(corners[j].begin(), corners[j].end());
      corners[j].erase(std::unique(corners[j].begin(), corners[j].end()), corners[j].end());
      added += corners[j].size() - baked[j].corners.size();
      baked[j].corners = std::move(corners[j]);
    }
  }
  return added;
}

}  // namespace rtm
