// Index buffer bounds and assembly (runtime/indices.h).
#include "rt_mesh/runtime/indices.h"

#include "rt_mesh/runtime/executor.h"

#include <algorithm>

namespace rtm {

namespace {

template <class Charts>
std::size_t capacity_of(const Charts& charts) {
  std::size_t tris = 0;
  for (const auto& c : charts)
    if (c.vertices.size() >= 3) tris += 2 * c.vertices.size() - 5;
  return std::max<std::size_t>(3, 3 * tris);
}

}  // namespace

std::size_t index_capacity(const BakedMesh& baked) { return capacity_of(baked.charts); }

std::size_t index_capacity(const AssetPrimitive& primitive) {
  return primitive.morph ? capacity_of(primitive.morph->charts) : capacity_of(primitive.baked.charts);
}

std::vector<std::uint32_t> vertex_charts(const AssetPrimitive& primitive) {
  const std::size_t n = primitive.source.mesh.positions.size();
  std::vector<std::uint32_t> chart(n, UINT32_MAX);
  if (primitive.morph)  // the union vertices of both ends: their first morph chart
    for (std::size_t c = 0; c < primitive.morph->charts.size(); ++c)
      for (std::uint32_t v : primitive.morph->charts[c].vertices)
        if (v < n && chart[v] == UINT32_MAX) chart[v] = static_cast<std::uint32_t>(c);
  for (std::size_t c = 0; c < primitive.baked.charts.size(); ++c)
    for (std::uint32_t v : primitive.baked.charts[c].vertices)
      if (v < n && chart[v] == UINT32_MAX) chart[v] = static_cast<std::uint32_t>(c);
  const auto& weld = primitive.source.weld;
  for (std::size_t v = 0; v < n; ++v) {
    if (chart[v] == UINT32_MAX && weld.size() == n && weld[v] < n) chart[v] = chart[weld[v]];
    if (chart[v] == UINT32_MAX) chart[v] = 0;
  }
  return chart;
}

std::size_t assemble_indices(std::span<const std::vector<Tri>> per_chart, std::span<const std::uint32_t> vertex_chart,
                             std::span<std::uint32_t> out, Executor* executor) {
  std::vector<std::size_t> offset(per_chart.size() + 1, 0);
  for (std::size_t c = 0; c < per_chart.size(); ++c) offset[c + 1] = offset[c] + 3 * per_chart[c].size();
  parallel_for(executor, per_chart.size(), [&](std::size_t c) {
    std::size_t k = offset[c];
    for (const Tri& t : per_chart[c]) {
      int first = 0;
      for (int i = 0; i < 3; ++i)
        if (t[std::size_t(i)] < vertex_chart.size() && vertex_chart[t[std::size_t(i)]] == c) {
          first = i;
          break;
        }
      out[k++] = t[std::size_t(first)];
      out[k++] = t[std::size_t((first + 1) % 3)];
      out[k++] = t[std::size_t((first + 2) % 3)];
    }
  });
  return offset.back();
}

// ---------------------------------------------------------------- IndexPool

void IndexPool::reset(std::size_t capacity) {
  capacity_ = capacity;
  idx_.clear();  // grows with size(): only the pages used are touched,
  idx_.reserve(3 * capacity);  // and reserving (virtual memory) spares the copies of growth
  size_ = 0;
  journal_.clear();
  // Every copy is stale: it makes a full copy until the next publish(), so
  // this generation's writes need no journal.
  base_ = ++gen_ + 1;
  journal_off_ = true;
}

std::uint64_t IndexPool::publish() {
  journal_off_ = false;
  return gen_++;
}

void IndexPool::note(std::uint32_t pos) {
  if (journal_off_) return;
  journal_.emplace_back(gen_, pos);
  // A journal longer than the list itself is not worth replaying: forget it,
  // so older copies make a full copy.
  if (journal_.size() > 2 * capacity() + 64) {
    journal_.clear();
    base_ = gen_ + 1;
  }
}

std::uint32_t IndexPool::add(const Tri& t) {
  const auto pos = static_cast<std::uint32_t>(size_++);
  if (idx_.size() < 3 * size_) idx_.resize(3 * size_);
  set(pos, t);
  return pos;
}

std::uint32_t IndexPool::remove(std::uint32_t pos) {
  const auto last = static_cast<std::uint32_t>(--size_);
  if (pos != last) set(pos, at(last));
  return last;
}

void IndexPool::set(std::uint32_t pos, const Tri& t) {
  idx_[3 * pos] = t[0], idx_[3 * pos + 1] = t[1], idx_[3 * pos + 2] = t[2];
  note(pos);
}

std::size_t IndexPool::copy_changes(std::uint64_t since, std::span<std::uint32_t> dst,
                                    std::vector<IndexRange>& ranges) const {
  const std::size_t n = 3 * size_;
  auto full = [&] {
    std::copy(idx_.begin(), idx_.begin() + std::ptrdiff_t(n), dst.begin());
    if (n) ranges.push_back({0, static_cast<std::uint32_t>(n)});
    return n;
  };
  if (since + 1 < base_ || since == 0) return full();
  thread_local std::vector<std::uint32_t> pos;
  pos.clear();
  // Replaying more writes than a quarter of the list costs more (a sort of
  // them) than copying it all.
  const std::size_t most = size_ / 4 + 64;
  for (auto it = journal_.rbegin(); it != journal_.rend() && it->first > since; ++it) {
    if (it->second < size_) pos.push_back(it->second);
    if (pos.size() > most) return full();
  }
  std::sort(pos.begin(), pos.end());
  pos.erase(std::unique(pos.begin(), pos.end()), pos.end());
  for (std::size_t k = 0; k < pos.size();) {
    std::size_t e = k + 1;
    while (e < pos.size() && pos[e] == pos[e - 1] + 1) ++e;
    const std::uint32_t first = 3 * pos[k], count = 3 * std::uint32_t(e - k);
    std::copy(idx_.begin() + first, idx_.begin() + first + count, dst.begin() + first);
    ranges.push_back({first, count});
    k = e;
  }
  return n;
}

void IndexPool::trim(std::uint64_t oldest) {
  // Generations only grow along the journal: the entries to drop are a prefix.
  const auto end = std::partition_point(journal_.begin(), journal_.end(),
                                        [&](const auto& e) { return e.first <= oldest; });
  if (end == journal_.begin()) return;
  journal_.erase(journal_.begin(), end);
  base_ = std::max(base_, oldest + 1);
}

}  // namespace rtm
