// rt_mesh/runtime/indices.h — index buffers from rebuilt charts: their size
// bound (so a caller sizes its buffer once, meshoptimizer style) and their
// assembly into the caller's span.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/math.h"

namespace rtm {

class Executor;  // runtime/executor.h

/// Upper bound of the index count of any rebuild: a regular triangulation of
/// n' <= n points with h' >= 3 hull vertices has 2n' - h' - 2 <= 2n - 5
/// triangles, summed over charts, times 3. At least 3. O(charts).
std::size_t index_capacity(const BakedMesh& baked);
/// The same for an asset primitive: a morph asset's bound comes from its
/// morph charts (the union of both ends' vertices).
std::size_t index_capacity(const AssetPrimitive& primitive);

/// Per attribute vertex of the primitive: the first chart that holds it (a
/// morph asset: its first morph chart; welded duplicates take their
/// representative's; 0 when none does). O(V + chart sizes).
std::vector<std::uint32_t> vertex_charts(const AssetPrimitive& primitive);

/// Writes the index list for per-chart triangles: chart by chart, each
/// triangle rotated (winding kept) so that its first vertex — the provoking
/// vertex that gives a flat chart id — belongs to that chart where one does.
/// Returns the number of indices written. Precondition: `out` holds them all
/// (index_capacity() is enough). O(indices); charts in parallel on
/// `executor` (null: this thread).
std::size_t assemble_indices(std::span<const std::vector<Tri>> per_chart, std::span<const std::uint32_t> vertex_chart,
                             std::span<std::uint32_t> out, Executor* executor = nullptr);

/// A run of indices [first, first + count) in an index list.
struct IndexRange {
  std::uint32_t first = 0, count = 0;
};

/// One primitive's index list as a pool of triangles, patched in place
/// (docs/DESIGN.md "Index buffers"): a triangle goes by moving the last one
/// into its place, so the list stays one contiguous draw; every position
/// written is journaled with the generation it was written in, so each of
/// several copies of the list (the engine's index slots) replays only what
/// changed since it was last brought up to date. A step costs O(changed
/// triangles) here and in every copy.
///
/// Threading: one writer at a time; copy_changes() may run concurrently with
/// nothing else but other copy_changes() calls (const).
class IndexPool {
 public:
  /// Empties the pool for up to `capacity` triangles; every copy is stale
  /// (its next copy_changes() is a full copy). O(1) amortised.
  void reset(std::size_t capacity);
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  /// Appends a triangle; returns its position. Precondition: size() < capacity().
  std::uint32_t add(const Tri& t);
  /// Removes the triangle at `pos`: the last triangle moves there. Returns
  /// the position the moved triangle came from (== pos when pos was last).
  std::uint32_t remove(std::uint32_t pos);
  /// Replaces the triangle at `pos`.
  void set(std::uint32_t pos, const Tri& t);
  Tri at(std::uint32_t pos) const { return {idx_[3 * pos], idx_[3 * pos + 1], idx_[3 * pos + 2]}; }
  /// The list: 3 * size() indices.
  std::span<const std::uint32_t> indices() const { return {idx_.data(), 3 * size_}; }

  /// The generation being written; publish() closes it and returns it: a
  /// copy made now holds the list as of that generation.
  std::uint64_t generation() const { return gen_; }
  std::uint64_t publish();
  /// Brings `dst` (a copy holding the list as of generation `since`; 0: never
  /// written) up to the list as of the last publish(): copies the triangles
  /// written after `since`, or everything when the journal does not reach
  /// back that far. Appends the index ranges written to `ranges` (sorted,
  /// merged) and returns the index count. Precondition: dst.size() >= 3 * size().
  /// O(changes log changes), or O(size) for a full copy.
  std::size_t copy_changes(std::uint64_t since, std::span<std::uint32_t> dst, std::vector<IndexRange>& ranges) const;
  /// The copies hold at least generation `oldest`: journal entries up to it
  /// can go. O(journal).
  void trim(std::uint64_t oldest);
  /// Journal entries kept (positions written and not trimmed).
  std::size_t journal_size() const { return journal_.size(); }

 private:
  void note(std::uint32_t pos);
  std::vector<std::uint32_t> idx_;
  std::size_t size_ = 0, capacity_ = 0;
  std::uint64_t gen_ = 1, base_ = 1;  // the journal holds every write of generations >= base_
  std::vector<std::pair<std::uint64_t, std::uint32_t>> journal_;
  bool journal_off_ = false;  // after reset(), until publish(): every copy is a full copy anyway
};

}  // namespace rtm
