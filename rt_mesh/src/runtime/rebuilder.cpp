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

ChartRebuilder::ChartRebuilder(const BakedMesh& baked, std::span<const Tri> mesh_triangles)
    : baked_(baked),
      guard_(std::make_unique<DiagonalGuard>(baked, mesh_triangles)),
      target_(baked.charts.size()),
      next_(baked.charts.size()),
      changed_(baked.charts.size(), 0),
      changes_(baked.charts.size(), 0),
      per_chart_(baked.charts.size()) {
  rt_.reserve(baked.charts.size());
  for (const BakedChart& c : baked.charts) rt_.emplace_back(c.uv, c.weights);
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
  rt_[c].triangles(baked_.charts[c].vertices, per_chart_[c]);
  target_[c].swap(keep);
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
    : primitive_(primitive), keys_(keys), vertex_chart_(vertex_charts(primitive)), capacity_(rtm::index_capacity(primitive)) {
  if (!primitive.morph) {
    mesh_triangles_ = chart_id_triangles(primitive);
    lod_ = std::make_unique<ChartRebuilder>(primitive.baked, mesh_triangles_);
  }
}

PrimitiveRebuilder::~PrimitiveRebuilder() = default;

const std::vector<std::vector<Tri>>& PrimitiveRebuilder::rebuild(const Selection& selection, Executor* executor) {
  if (primitive_.morph) {
    // Every chart moves with t.
    morph_tris_ = morph_chart_triangles(*primitive_.morph, std::clamp(double(selection.morph_t), 0.0, 1.0), nullptr,
                                        executor);
    last_rebuilt_ = morph_tris_.size();
    current_ = &morph_tris_;
  } else {
    lod_->update(kept_for_selection(primitive_, keys_, selection), executor);
    last_rebuilt_ = lod_->last_rebuilt_charts();
    current_ = &lod_->chart_triangles();
  }
  return *current_;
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
