// Per-chart rebuild for LOD and morph (runtime/rebuilder.h).
#include "rt_mesh/runtime/rebuilder.h"

#include <algorithm>

#include "diagonal_guard.h"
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

ChartRebuilder::ChartRebuilder(const BakedMesh& baked)
    : baked_(baked), guard_(std::make_unique<DiagonalGuard>(baked)), last_keep_(baked.charts.size()), per_chart_(baked.charts.size()) {}

const std::vector<Tri>& ChartRebuilder::rebuild(std::span<const std::uint8_t> kept) {
  last_rebuilt_ = 0;
  std::vector<std::uint8_t> keep;
  for (std::size_t c = 0; c < baked_.charts.size(); ++c) {
    const BakedChart& chart = baked_.charts[c];
    keep.resize(chart.vertices.size());
    for (std::size_t i = 0; i < chart.vertices.size(); ++i) {
      const std::uint32_t v = chart.vertices[i];
      keep[i] = v < kept.size() && kept[v];
    }
    // Boundary vertices that are corners are kept regardless (kept_vertices
    // already does it; a caller-made kept set may not).
    if (!first_ && keep == last_keep_[c]) continue;
    std::size_t count = 0;
    for (auto k : keep) count += k;
    if (count < 3) {
      per_chart_[c].clear();
    } else {
      // The kept set as asked, plus the interior vertices DiagonalGuard adds
      // so no diagonal between linked boundary vertices can double an edge.
      std::vector<std::uint8_t> guarded = keep;
      guard_->repair(static_cast<std::uint32_t>(c), guarded, nullptr, &per_chart_[c]);
    }
    last_keep_[c] = keep;
    ++last_rebuilt_;
  }
  first_ = false;
  all_.clear();
  for (const auto& tris : per_chart_) all_.insert(all_.end(), tris.begin(), tris.end());
  return all_;
}

ChartRebuilder::~ChartRebuilder() = default;

std::vector<std::uint8_t> kept_for_selection(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection) {
  const BakedMesh& b = primitive.baked;
  if (selection.pixel_error > 0 && !b.lod_error.empty())
    return kept_for_view(b, b.lod_error, primitive.source.mesh.positions, selection);
  return kept_vertices(b, keys, selection.level);
}

PrimitiveRebuilder::PrimitiveRebuilder(const AssetPrimitive& primitive, std::span<const float> keys)
    : primitive_(primitive), keys_(keys), vertex_chart_(vertex_charts(primitive)), capacity_(rtm::index_capacity(primitive)) {
  if (!primitive.morph) lod_ = std::make_unique<ChartRebuilder>(primitive.baked);
}

PrimitiveRebuilder::~PrimitiveRebuilder() = default;

const std::vector<std::vector<Tri>>& PrimitiveRebuilder::rebuild(const Selection& selection) {
  if (primitive_.morph) {
    // Every chart moves with t.
    morph_tris_ = morph_chart_triangles(*primitive_.morph, std::clamp(double(selection.morph_t), 0.0, 1.0));
    last_rebuilt_ = morph_tris_.size();
    current_ = &morph_tris_;
  } else {
    lod_->rebuild(kept_for_selection(primitive_, keys_, selection));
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

std::size_t PrimitiveRebuilder::write_indices(std::span<std::uint32_t> out) const {
  if (!current_) return 0;
  return assemble_indices(*current_, vertex_chart_, out);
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
