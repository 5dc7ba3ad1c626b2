// The whole primitive's rebuild: LOD through ChartRebuilder, morph through
// MorphEvaluator, the stored-triangle fallback (runtime/rebuilder.h
// PrimitiveRebuilder, chart_id_triangles, kept_for_selection).
#include "rt_mesh/runtime/rebuilder.h"

#include <algorithm>

#include "diagonal_guard.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/indices.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace rtm {

std::vector<Tri> chart_id_triangles(const AssetPrimitive& primitive) {
  const SourcePrimitive& src = primitive.source;
  const BakedMesh& b = primitive.baked;
  const std::size_t n = src.mesh.positions.size();
  const auto local = chart_local_triangles(
      b, src.mesh.triangles, src.weld.size() == n ? std::span<const std::uint32_t>(src.weld) : std::span<const std::uint32_t>());
  std::vector<Tri> out(src.mesh.triangles.begin(), src.mesh.triangles.end());
  if (local.empty() || b.face_chart.size() != out.size()) return out;
  // chart_local_triangles lists each chart's faces in face order.
  std::vector<std::size_t> next(b.charts.size(), 0);
  for (std::size_t f = 0; f < out.size(); ++f) {
    const std::size_t c = b.face_chart[f];
    if (c >= b.charts.size()) continue;
    const Tri& t = local[c][next[c]++];
    if (t[0] == UINT32_MAX) continue;  // a vertex the chart does not hold: as given
    for (int k = 0; k < 3; ++k) out[f][std::size_t(k)] = b.charts[c].vertices[t[std::size_t(k)]];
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
      capacity_(std::max(rtm::index_capacity(primitive), 3 * primitive.source.mesh.triangles.size())),
      morph_(primitive.morph != nullptr) {
  if (morph_) {
    pool_.reset(capacity_ / 3);
    return;
  }
  const auto& weld = primitive.source.weld;
  // The stored faces seed the charts (each face's vertex by id, else by
  // welded position within its chart): charts that disagree with them
  // (vertices shuffled, offsets shifted, weights or uv altered after the
  // bake) cannot rebuild this surface, and the stored one is drawn.
  levels_ = std::make_unique<LevelIndex>(primitive.baked, keys);
  lod_ = std::make_unique<ChartRebuilder>(
      primitive.baked, primitive.source.mesh.triangles,
      weld.size() == primitive.source.mesh.positions.size() ? std::span<const std::uint32_t>(weld)
                                                             : std::span<const std::uint32_t>(),
      vertex_chart_, &pool_, keys.size() == primitive.source.mesh.positions.size() ? levels_->order()
                                                                                     : std::vector<std::uint32_t>{});
  at_level_ = true, level_ = 1.0f;  // the seed is full detail
  if (const std::size_t c = lod_->first_bad_chart(); c != SIZE_MAX)
    force_fallback("chart " + std::to_string(c) + ": " + lod_->chart_problem(c));
}

PrimitiveRebuilder::~PrimitiveRebuilder() = default;

void PrimitiveRebuilder::rebuild(const Selection& selection, Executor* executor) {
  last_rebuilt_ = 0, last_changed_ = 0;
  if (!fallback_.empty()) return;  // the stored triangles do not change
  if (morph_) {
    // Every chart moves with t.
    if (!morph_eval_) morph_eval_ = std::make_unique<MorphEvaluator>(*primitive_.morph, executor);
    const auto per = morph_eval_->chart_triangles(std::clamp(double(selection.morph_t), 0.0, 1.0), nullptr, executor);
    fill_pool(per);
    last_rebuilt_ = per.size();
    return;
  }
  const BakedMesh& b = primitive_.baked;
  came_.clear(), went_.clear();
  if (selection.pixel_error > 0 && !b.lod_error.empty()) {
    // Screen-space: every vertex's error against its distance (O(V)), diffed.
    wanted_ = wanted_for_view(b, b.lod_error, primitive_.source.mesh.positions, selection);
    const auto& now = lod_->kept();
    for (std::size_t v = 0; v < now.size(); ++v) {
      const std::uint8_t k = v < wanted_.size() ? wanted_[v] : 0;
      if (k != now[v]) (k ? came_ : went_).push_back(std::uint32_t(v));
    }
    at_level_ = false;
  } else if (at_level_) {
    levels_->changes(level_, selection.level, came_, went_);
    level_ = selection.level;
  } else {
    wanted_ = wanted_vertices(b, keys_, selection.level);
    const auto& now = lod_->kept();
    for (std::size_t v = 0; v < now.size(); ++v) {
      const std::uint8_t k = v < wanted_.size() ? wanted_[v] : 0;
      if (k != now[v]) (k ? came_ : went_).push_back(std::uint32_t(v));
    }
    at_level_ = true, level_ = selection.level;
  }
  lod_->update_changes(came_, went_, executor);
  last_rebuilt_ = lod_->last_rebuilt_charts();
  last_changed_ = came_.size() + went_.size();
  if (const std::size_t c = lod_->first_bad_chart(); c != SIZE_MAX)
    force_fallback("chart " + std::to_string(c) + ": " + lod_->chart_problem(c));
  else if (!lod_->overlap().empty())
    force_fallback(lod_->overlap());
}

void PrimitiveRebuilder::fill_pool(const std::vector<std::vector<Tri>>& per_chart) {
  pool_.reset(capacity_ / 3);
  for (std::size_t c = 0; c < per_chart.size(); ++c)
    for (Tri t : per_chart[c]) {
      for (int i = 0; i < 3; ++i)
        if (t[std::size_t(i)] < vertex_chart_.size() && vertex_chart_[t[std::size_t(i)]] == c) {
          std::rotate(t.begin(), t.begin() + i, t.end());
          break;
        }
      pool_.add(t);
    }
}

void PrimitiveRebuilder::force_fallback(const std::string& why) {
  if (!fallback_.empty()) return;
  fallback_ = why.empty() ? std::string("fallback requested") : why;
  // The asset's own indices (the full-detail faces as stored), grouped by the
  // chart of each face; a morph's, the source input's own triangles (what it
  // draws at t = 0), grouped by the chart of their first vertex.
  const BakedMesh& b = primitive_.baked;
  const auto& tris = primitive_.source.mesh.triangles;
  const std::size_t K = std::max<std::size_t>(1, primitive_.morph ? primitive_.morph->charts.size() : b.charts.size());
  std::vector<std::vector<Tri>> stored(K);
  if (primitive_.morph && !primitive_.morph->source_input_triangles.empty()) {
    for (const Tri& t : primitive_.morph->source_input_triangles)
      stored[t[0] < vertex_chart_.size() && vertex_chart_[t[0]] < K ? vertex_chart_[t[0]] : 0].push_back(t);
    fill_pool(stored);
    return;
  }
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const std::size_t c = f < b.face_chart.size() && b.face_chart[f] < K ? b.face_chart[f] : 0;
    stored[c].push_back(tris[f]);
  }
  fill_pool(stored);
}

std::size_t PrimitiveRebuilder::write_indices(std::span<std::uint32_t> out) const {
  const auto idx = pool_.indices();
  std::copy(idx.begin(), idx.end(), out.begin());
  return idx.size();
}

const std::vector<std::vector<Tri>>& PrimitiveRebuilder::chart_triangles() const {
  if (lod_ && fallback_.empty()) return lod_->chart_triangles();
  // Morph or fallback: the pool's triangles grouped by the chart of their first vertex.
  const std::size_t K = std::max<std::size_t>(1, morph_ ? primitive_.morph->charts.size() : primitive_.baked.charts.size());
  tris_.assign(K, {});
  for (std::uint32_t k = 0; k < pool_.size(); ++k) {
    const Tri t = pool_.at(k);
    const std::size_t c = t[0] < vertex_chart_.size() && vertex_chart_[t[0]] < K ? vertex_chart_[t[0]] : 0;
    tris_[c].push_back(t);
  }
  return tris_;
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
