// Per-chart rebuild for LOD and morph (runtime/rebuilder.h).
#include "rt_mesh/runtime/rebuilder.h"

#include <algorithm>
#include <unordered_map>

#include "diagonal_guard.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/indices.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace rtm {

RegularTriangulation rebuild_chart(const BakedChart& chart, std::span<const std::uint8_t> keep) {
  if (keep.empty()) return regular_triangulation(chart.uv, chart.weights, chart.vertices);
  std::vector<float> uv, w;
  std::vector<std::uint32_t> ids;
  for (std::size_t i = 0; i < chart.vertices.size(); ++i) {
    if (!keep[i]) continue;
    uv.push_back(chart.uv[2 * i]), uv.push_back(chart.uv[2 * i + 1]);
    w.push_back(chart.weights[i]);
    ids.push_back(chart.vertices[i]);
  }
  return regular_triangulation(uv, w, ids);
}

ChartRebuilder::ChartRebuilder(const BakedMesh& baked, std::span<const Tri> mesh_triangles,
                               std::span<const std::uint32_t> weld)
    : baked_(baked),
      guard_(std::make_unique<DiagonalGuard>(baked, mesh_triangles, weld)),
      target_(baked.charts.size()),
      next_(baked.charts.size()),
      changed_(baked.charts.size(), 0),
      changes_(baked.charts.size(), 0),
      per_chart_(baked.charts.size()),
      problem_(baked.charts.size()),
      local_(baked.charts.size()) {
  rt_.reserve(baked.charts.size());
  std::size_t largest = 0;
  for (const BakedChart& c : baked.charts) {
    rt_.emplace_back(c.uv, c.weights);
    largest = std::max(largest, c.vertices.size());
  }
  identity_.resize(largest);
  for (std::uint32_t i = 0; i < identity_.size(); ++i) identity_[i] = i;
}

ChartRebuilder::~ChartRebuilder() = default;

void ChartRebuilder::update_chart(std::size_t c) {
  std::vector<std::uint8_t>& keep = next_[c];
  // The kept set as asked, plus the interior vertices the guard adds so no
  // diagonal between linked boundary vertices can double an edge (fewer than
  // three points: no triangle, and the guard has nothing to do).
  changes_[c] = rt_[c].assign(keep);
  const std::vector<std::uint32_t> added = guard_->repair(static_cast<std::uint32_t>(c), rt_[c], keep);
  for (std::uint32_t i : added) keep[i] = 0;  // target_ is the set as asked
  changes_[c] += added.size();
  // Chart-local triangles once: checked (untrusted data: a valid disk of the
  // kept set), then mapped to mesh ids.
  const std::vector<std::uint32_t>& ids = baked_.charts[c].vertices;
  rt_[c].triangles(std::span<const std::uint32_t>(identity_.data(), ids.size()), local_[c]);
  problem_[c] = check_chart_triangles(baked_.charts[c], keep, local_[c]);
  per_chart_[c].resize(local_[c].size());
  for (std::size_t k = 0; k < local_[c].size(); ++k)
    for (std::size_t e = 0; e < 3; ++e) per_chart_[c][k][e] = ids[local_[c][k][e]];
  target_[c].swap(keep);
}

std::string check_chart_triangles(const BakedChart& chart, std::span<const std::uint8_t> keep,
                                  std::span<const Tri> tris) {
  const std::size_t n = chart.vertices.size();
  auto str = [](std::size_t v) { return std::to_string(v); };
  std::vector<std::uint8_t> on_boundary(n, 0);
  for (std::uint32_t b : chart.boundary)
    if (b < n) on_boundary[b] = 1;
  auto kept = [&](std::uint32_t v) { return v < keep.size() ? keep[v] != 0 : true; };
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * tris.size());
  std::vector<std::uint8_t> used(n, 0);
  for (const Tri& t : tris) {
    for (std::uint32_t v : t) {
      if (v >= n) return "triangle vertex " + str(v) + " out of range";
      if (on_boundary[v] && !kept(v)) return "boundary vertex " + str(chart.vertices[v]) + " is used but not kept";
      used[v] = 1;
    }
    const double ax = chart.uv[2 * t[0]], ay = chart.uv[2 * t[0] + 1];
    const double bx = chart.uv[2 * t[1]], by = chart.uv[2 * t[1] + 1];
    const double cx = chart.uv[2 * t[2]], cy = chart.uv[2 * t[2] + 1];
    const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (!(area > 0))
      return "triangle (" + str(chart.vertices[t[0]]) + "," + str(chart.vertices[t[1]]) + "," +
             str(chart.vertices[t[2]]) + ") is not counter-clockwise in the chart's uv";
    for (int k = 0; k < 3; ++k)
      directed.push_back((std::uint64_t(t[std::size_t(k)]) << 32) | t[std::size_t((k + 1) % 3)]);
  }
  std::sort(directed.begin(), directed.end());
  for (std::size_t i = 1; i < directed.size(); ++i)
    if (directed[i] == directed[i - 1])
      return "edge (" + str(chart.vertices[directed[i] >> 32]) + "," + str(chart.vertices[directed[i] & 0xffffffffu]) +
             ") is in two triangles with one orientation";
  // The open edges: exactly the chords between consecutive kept boundary vertices.
  std::vector<std::uint32_t> loop;
  for (std::uint32_t b : chart.boundary)
    if (b < n && kept(b)) loop.push_back(b);
  std::vector<std::uint64_t> chords;
  if (loop.size() >= 3)
    for (std::size_t i = 0; i < loop.size(); ++i)
      chords.push_back((std::uint64_t(loop[i]) << 32) | loop[(i + 1) % loop.size()]);
  std::sort(chords.begin(), chords.end());
  std::size_t open = 0, undirected = 0;
  for (std::uint64_t e : directed) {
    const std::uint64_t rev = (e << 32) | (e >> 32);
    const bool twin = std::binary_search(directed.begin(), directed.end(), rev);
    undirected += twin ? (e < rev ? 1 : 0) : 1;
    if (twin) continue;
    ++open;
    if (!std::binary_search(chords.begin(), chords.end(), e))
      return "open edge (" + str(chart.vertices[e >> 32]) + "," + str(chart.vertices[e & 0xffffffffu]) +
             ") is not a chord of the kept boundary (a crack)";
  }
  if (open != chords.size())
    return str(open) + " open edges for " + str(chords.size()) + " chords of the kept boundary";
  std::size_t v_used = 0;
  for (std::uint8_t u : used) v_used += u;
  if (!tris.empty() && (long long)v_used - (long long)undirected + (long long)tris.size() != 1)
    return "not a disk (Euler characteristic " +
           std::to_string((long long)v_used - (long long)undirected + (long long)tris.size()) + ")";
  return {};
}

void ChartRebuilder::update(std::span<const std::uint8_t> kept, Executor* executor) {
  const std::size_t K = baked_.charts.size();
  // Which charts' kept sets changed (a chart's vertices are one contiguous list: cheap to compare).
  parallel_for(executor, K, [&](std::size_t c) {
    const BakedChart& chart = baked_.charts[c];
    std::vector<std::uint8_t>& keep = next_[c];
    keep.resize(chart.vertices.size());
    for (std::size_t i = 0; i < chart.vertices.size(); ++i) {
      const std::uint32_t v = chart.vertices[i];
      keep[i] = v < kept.size() && kept[v];
    }
    changed_[c] = first_ || keep != target_[c];
    changes_[c] = 0;
  });
  std::vector<std::size_t> todo;
  for (std::size_t c = 0; c < K; ++c)
    if (changed_[c]) todo.push_back(c);
  // Largest first: a big chart started last would finish last.
  std::sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) {
    return baked_.charts[a].vertices.size() > baked_.charts[b].vertices.size();
  });
  parallel_for(executor, todo.size(), [&](std::size_t k) { update_chart(todo[k]); }, 1);
  todo_ = todo;
  first_bad_ = SIZE_MAX;
  for (std::size_t c : todo)
    if (!problem_[c].empty()) first_bad_ = std::min(first_bad_, c);
  last_rebuilt_ = todo.size();
  last_changes_ = 0;
  for (std::size_t c : todo) last_changes_ += changes_[c];
  first_ = false;
}

const std::vector<Tri>& ChartRebuilder::rebuild(std::span<const std::uint8_t> kept, Executor* executor) {
  update(kept, executor);
  all_.clear();
  for (const auto& tris : per_chart_) all_.insert(all_.end(), tris.begin(), tris.end());
  return all_;
}

std::vector<Tri> chart_id_triangles(const AssetPrimitive& primitive) {
  const SourcePrimitive& src = primitive.source;
  const BakedMesh& b = primitive.baked;
  const std::size_t n = src.mesh.positions.size();
  const bool welds = src.weld.size() == n;
  // Per chart: its vertices, and its vertex at each welded position (a chart
  // holds one attribute vertex per position: charts never cross a seam).
  std::unordered_map<std::uint64_t, std::uint32_t> at;  // (chart, vertex or weld) -> chart vertex
  auto key = [](std::size_t c, std::uint32_t v, bool welded) {
    return (std::uint64_t(c) << 33) | (std::uint64_t(welded) << 32) | v;
  };
  for (std::size_t c = 0; c < b.charts.size(); ++c)
    for (std::uint32_t v : b.charts[c].vertices) {
      at.emplace(key(c, v, false), v);
      if (welds && v < n) at.emplace(key(c, src.weld[v], true), v);
    }
  std::vector<Tri> out;
  out.reserve(src.mesh.triangles.size());
  for (std::size_t f = 0; f < src.mesh.triangles.size(); ++f) {
    const std::size_t c = f < b.face_chart.size() ? b.face_chart[f] : 0;
    Tri t = src.mesh.triangles[f];
    for (std::uint32_t& v : t) {
      if (at.count(key(c, v, false))) continue;
      if (welds && v < n)
        if (auto it = at.find(key(c, src.weld[v], true)); it != at.end()) v = it->second;
    }
    out.push_back(t);
  }
  return out;
}

std::vector<std::uint8_t> kept_for_selection(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection) {
  const BakedMesh& b = primitive.baked;
  if (selection.pixel_error > 0 && !b.lod_error.empty())
    return kept_for_view(b, b.lod_error, primitive.source.mesh.positions, selection);
  return kept_vertices(b, keys, selection.level);
}

PrimitiveRebuilder::PrimitiveRebuilder(const AssetPrimitive& primitive, std::span<const float> keys)
    : primitive_(primitive),
      keys_(keys),
      vertex_chart_(vertex_charts(primitive)),
      // Room for the stored triangles too (the fallback draws them).
      capacity_(std::max(rtm::index_capacity(primitive), 3 * primitive.source.mesh.triangles.size())) {
  if (!primitive.morph) {
    mesh_triangles_ = chart_id_triangles(primitive);
    const auto& weld = primitive.source.weld;
    lod_ = std::make_unique<ChartRebuilder>(
        primitive.baked, mesh_triangles_,
        weld.size() == primitive.source.mesh.positions.size() ? std::span<const std::uint32_t>(weld)
                                                               : std::span<const std::uint32_t>());
    // Charts that disagree with the stored faces (vertices shuffled, offsets
    // shifted after the bake) cannot rebuild this surface: the stored one is drawn.
    if (Status s = check_chart_faces(primitive.baked, primitive.source.mesh.triangles, primitive.source.weld,
                                     primitive.source.name);
        !s)
      force_fallback(s.error().message);
  }
}

PrimitiveRebuilder::~PrimitiveRebuilder() = default;

const std::vector<std::vector<Tri>>& PrimitiveRebuilder::rebuild(const Selection& selection, Executor* executor) {
  if (!fallback_.empty()) {
    last_rebuilt_ = 0;  // the stored triangles do not change
    current_ = &stored_;
  } else if (primitive_.morph) {
    // Every chart moves with t.
    morph_tris_ = morph_chart_triangles(*primitive_.morph, std::clamp(double(selection.morph_t), 0.0, 1.0), nullptr,
                                        executor);
    last_rebuilt_ = morph_tris_.size();
    current_ = &morph_tris_;
  } else if (fallback_.empty()) {
    lod_->update(kept_for_selection(primitive_, keys_, selection), executor);
    last_rebuilt_ = lod_->last_rebuilt_charts();
    current_ = &lod_->chart_triangles();
    if (const std::size_t c = lod_->first_bad_chart(); c != SIZE_MAX)
      force_fallback("chart " + std::to_string(c) + ": " + lod_->chart_problem(c));
    else if (std::string why = check_across_charts(); !why.empty())
      force_fallback(why);
  }
  return *current_;
}

std::string PrimitiveRebuilder::check_across_charts() {
  // Two charts building one directed edge between shared boundary vertices
  // overlap (an edge in four faces): only such edges can meet across charts.
  const BakedMesh& b = primitive_.baked;
  const auto& weld = primitive_.source.weld;
  const std::size_t n = primitive_.source.mesh.positions.size();
  if (on_boundary_.empty()) {
    on_boundary_.assign(n, 0);
    for (const BakedChart& c : b.charts)
      for (std::uint32_t k : c.boundary)
        if (c.vertices[k] < n) on_boundary_[c.vertices[k]] = 1;
    chords_.assign(b.charts.size(), {});
  }
  auto W = [&](std::uint32_t v) { return v < weld.size() ? weld[v] : v; };
  const auto& per_chart = lod_->chart_triangles();
  std::string problem;
  // Every rebuilt chart's old edges out first, then the new ones in: a chart
  // still counted with its old edges would meet another's new ones.
  for (std::size_t c : lod_->last_rebuilt_list())
    for (std::uint64_t e : chords_[c])
      if (auto it = chord_count_.find(e); it != chord_count_.end() && --it->second == 0) chord_count_.erase(it);
  for (std::size_t c : lod_->last_rebuilt_list()) {
    chords_[c].clear();
    for (const Tri& t : per_chart[c])
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[std::size_t(k)], bb = t[std::size_t((k + 1) % 3)];
        if (a < n && bb < n && on_boundary_[a] && on_boundary_[bb])
          chords_[c].push_back((std::uint64_t(W(a)) << 32) | W(bb));
      }
    for (std::uint64_t e : chords_[c])
      if (++chord_count_[e] > 1 && problem.empty()) {
        std::size_t other = SIZE_MAX;
        for (std::size_t d = 0; d < chords_.size() && other == SIZE_MAX; ++d)
          if (d != c && std::find(chords_[d].begin(), chords_[d].end(), e) != chords_[d].end()) other = d;
        problem = "charts " + std::to_string(c) + " and " +
                  (other == SIZE_MAX ? std::string("itself") : std::to_string(other)) + " both build edge (" +
                  std::to_string(e >> 32) + "," + std::to_string(e & 0xffffffffu) + ") (charts overlap)";
      }
  }
  return problem;
}

void PrimitiveRebuilder::force_fallback(const std::string& why) {
  if (!fallback_.empty()) return;
  fallback_ = why.empty() ? std::string("fallback requested") : why;
  use_stored_triangles();
}

void PrimitiveRebuilder::use_stored_triangles() {
  // The asset's own indices (the full-detail faces as stored), grouped by the
  // chart of each face so the index assembly is unchanged.
  const BakedMesh& b = primitive_.baked;
  const auto& tris = primitive_.source.mesh.triangles;
  const std::size_t K = std::max<std::size_t>(1, primitive_.morph ? primitive_.morph->charts.size() : b.charts.size());
  stored_.assign(K, {});
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const std::size_t c = f < b.face_chart.size() && b.face_chart[f] < K ? b.face_chart[f] : 0;
    stored_[c].push_back(tris[f]);
  }
  current_ = &stored_;
}

std::size_t PrimitiveRebuilder::index_count() const {
  std::size_t n = 0;
  if (current_)
    for (const auto& tris : *current_) n += 3 * tris.size();
  return n;
}

std::size_t PrimitiveRebuilder::write_indices(std::span<std::uint32_t> out, Executor* executor) const {
  if (!current_) return 0;
  return assemble_indices(*current_, vertex_chart_, out, executor);
}

std::vector<std::uint32_t> reference_indices(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection) {
  PrimitiveRebuilder rebuilder(primitive, keys);
  rebuilder.rebuild(selection);
  std::vector<std::uint32_t> out(rebuilder.index_count());
  out.resize(rebuilder.write_indices(out));
  return out;
}

}  // namespace rtm
