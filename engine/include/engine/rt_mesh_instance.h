// engine/rt_mesh_instance.h — an RT mesh on the GPU: static vertices and
// connectivity that a worker thread rebuilds for the newest Selection,
// double-buffered (DESIGN.md "Runtime and threading"; paper §IV: the regular
// triangulation of the kept weighted uv points, rebuilt on the fly).
//
// Buffers. One static vertex buffer (MeshVertex: position, morph target,
// normal, target normal, chart id) and two host-visible index buffers, the
// slots. The render thread draws the *front* slot. The worker writes only a
// *free* slot: one that is neither shown, nor published and waiting, nor read
// by a frame still in flight. Protocol:
//   worker:  take the newest request (mutex, a few instructions)
//            -> kept set + rtm::ChartRebuilder::rebuild (CGAL; no lock held;
//               only charts whose kept set changed are recomputed)
//            -> wait for a free slot (mutex + condition variable)
//            -> write the indices into its mapped memory, flush
//            -> publish: published_.store(slot, release)
//   render thread, at a frame boundary (update()):
//            published_.exchange(-1, acquire) -> that slot becomes the front;
//            the old front is retired with the ticket of the last frame that
//            may read it (Device::frame_number()) and becomes free once
//            Device::is_complete(ticket) — the same fences that the per-frame
//            deletion lists wait for.
// Requests coalesce: post() overwrites a request the worker has not taken
// yet (newest wins). Lavapipe memory is host memory, so the worker writes the
// mapped index buffer directly: no staging copy, no transfer queue; on
// non-coherent memory it flushes before publishing.
//
// Morph: positions are drawn at the morph t of the *shown* connectivity (each
// slot carries the Selection it was built for), never at a newer t, so no
// triangle folds (DESIGN.md "Morphing").
//
// Threads (bgfx style; each function names who may call it):
//   any thread     post(), latest_request(), stats()
//   render thread  the thread that runs the Device's frames: update(),
//                  shown(), draw_view(), wait_shown(), draw_instance()
//   owner          create() and destruction, with no other call in progress;
//                  destruction joins the worker and retires every buffer.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include <glm/glm.hpp>

#include "engine/buffer.h"
#include "engine/device.h"
#include "engine/pipeline.h"
#include "engine/renderer.h"
#include "rt_mesh/asset.h"
#include "rt_mesh/result.h"
#include "rt_mesh/select.h"

namespace rtm::engine {

/// What the connectivity is built for. A small value type: copy it, compare it.
struct Selection {
  float level = 1.0f;    ///< LOD level in [0, 1]; 1 = full detail (rtm::kept_vertices); morph assets ignore it
  float morph_t = 0.0f;  ///< morph parameter in [0, 1]; the shown positions use this t
  // A view-dependent key (DESIGN.md "LOD": camera distance) adds its inputs
  // here (e.g. `std::optional<glm::vec3> eye; float pixel_error;`) and one
  // branch in kept_for_selection(); equality stays memberwise, so coalescing
  // and the tests keep working unchanged.
  friend bool operator==(const Selection&, const Selection&) = default;
};

/// The per-vertex LOD keys of a primitive (index = attribute vertex id, one
/// per vertex of primitive.source.mesh). The one place to swap the key: uses
/// the asset's keys when BakedMesh carries them (lod_curvature), otherwise a
/// discrete curvature rank — |angle defect| on the welded mesh, ranked into
/// (0, 1], ties spread by a hash of the vertex id — so level L keeps about a
/// fraction L of the vertices, the most curved first. Welded duplicates get
/// the same key. Any thread.
LodKeys lod_keys(const AssetPrimitive& primitive);

/// Kept flag per attribute vertex for a selection (rtm::kept_vertices on the
/// level; corners always kept). Any thread.
std::vector<std::uint8_t> kept_for_selection(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection);

/// The static vertices of a primitive: positions, morph target (a morph
/// asset's t = 1 positions; = positions otherwise), area-weighted normals of the welded
/// mesh, and per vertex the first chart that holds it (welded duplicates take
/// their representative's). Any thread.
std::vector<MeshVertex> rt_mesh_vertices(const AssetPrimitive& primitive);

/// Upper bound of the index count of any rebuild: a regular triangulation of
/// n' <= n points with h' >= 3 hull vertices has 2n' - h' - 2 <= 2n - 5
/// triangles, summed over charts, times 3. At least 3.
std::size_t index_capacity(const BakedMesh& baked);
/// The same for an asset primitive: a morph asset's bound comes from its
/// morph charts (the union of both ends' vertices).
std::size_t index_capacity(const AssetPrimitive& primitive);

/// Writes the index list the instance publishes for per-chart triangles
/// (ChartRebuilder::chart_triangles()): chart by chart, each triangle rotated
/// (winding kept) so that its first vertex — the provoking vertex that gives
/// the flat chart id — belongs to that chart where one does. Returns the
/// number of indices written. Precondition: out holds them all (index_capacity).
std::size_t assemble_indices(std::span<const std::vector<Tri>> per_chart, std::span<const std::uint32_t> vertex_chart,
                             std::span<std::uint32_t> out);

/// The index list for a selection, rebuilt from scratch by a fresh
/// ChartRebuilder: what the instance must show for it. Any thread (tests).
std::vector<std::uint32_t> reference_indices(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection);

struct RtMeshInstanceCreateInfo {
  /// Built and shown before create() returns.
  Selection initial{};
};

/// The connectivity the render thread draws now.
struct ShownConnectivity {
  Selection selection{};
  std::uint64_t request = 0;  ///< the post() id it answers
  std::uint32_t index_count = 0;
  VkBuffer indices = VK_NULL_HANDLE;
  /// The mapped memory the GPU reads (the slot's contents): stable until the
  /// next update() of the render thread. For tests.
  std::span<const std::uint32_t> host_indices;
};

struct RebuildStats {
  std::uint64_t rebuilds = 0;        ///< requests the worker rebuilt (coalesced ones not counted)
  std::uint64_t charts_rebuilt = 0;  ///< charts recomputed over all rebuilds
  std::size_t last_charts_rebuilt = 0;
  double last_seconds = 0;           ///< kept set + rebuild + write, last request
  double total_seconds = 0;
  std::uint64_t swaps = 0;           ///< publishes the render thread swapped in
};

class RtMeshInstance {
 public:
  /// Uploads the static vertices, allocates both index slots
  /// (index_capacity), starts the worker and waits until the initial
  /// selection is built and shown. Owner thread; the Device must be outside a
  /// frame and outlive the instance. The primitive is moved in.
  static Result<std::unique_ptr<RtMeshInstance>> create(Device& device, AssetPrimitive primitive,
                                                        const RtMeshInstanceCreateInfo& info = {});
  /// Stops and joins the worker (it wakes from any wait), then retires every
  /// buffer through the Device. Owner thread, no other call in progress.
  ~RtMeshInstance();
  RtMeshInstance(const RtMeshInstance&) = delete;
  RtMeshInstance& operator=(const RtMeshInstance&) = delete;

  /// Asks for connectivity for `selection`; replaces a request the worker has
  /// not started. Returns its id (increasing from 1). Any thread.
  std::uint64_t post(const Selection& selection);
  /// The id of the newest post(). Any thread.
  std::uint64_t latest_request() const;

  /// Frame boundary: frees retired slots whose last frame has completed and
  /// swaps in a published slot. Returns whether the shown connectivity
  /// changed, or the worker's error (re-raised here, Filament style).
  /// Render thread, outside a Device frame.
  Result<bool> update();
  /// The shown connectivity (valid until the next update()). Render thread.
  const ShownConnectivity& shown() const { return shown_; }
  /// Vertex and front index buffer for Renderer::draw. Render thread.
  /// morph_t is the shown selection's t. Render thread.
  MeshDraw draw_view() const {
    return {vertices_.vk(), shown_.indices, shown_.index_count, shown_.selection.morph_t};
  }
  /// Blocks until a buffer answering `request` or a newer one is shown,
  /// waiting for frames in flight where a slot is still retiring. Fails on
  /// the worker's error or after `timeout`. Render thread, outside a frame.
  Status wait_shown(std::uint64_t request, std::chrono::milliseconds timeout = std::chrono::seconds(120));

  /// Any thread.
  RebuildStats stats() const;

  // Static data (any thread).
  const AssetPrimitive& primitive() const { return primitive_; }
  std::span<const float> keys() const { return keys_; }
  std::uint32_t vertex_count() const { return vertex_count_; }
  std::size_t index_capacity() const { return capacity_; }
  /// Bounding sphere of the vertices the charts hold.
  glm::vec3 center() const { return center_; }
  float radius() const { return radius_; }
  VkBuffer vertex_buffer() const { return vertices_.vk(); }

 private:
  struct Slot {
    Buffer buffer;
    // Written by the worker while it owns the slot; read by the render
    // thread after acquiring the publish.
    std::uint32_t count = 0;
    Selection selection{};
    std::uint64_t request = 0;
  };
  struct Request {
    Selection selection;
    std::uint64_t id = 0;
  };
  static constexpr int kSlots = 2;

  RtMeshInstance(Device& device, AssetPrimitive primitive);
  void run();  // the worker
  void stop_worker();

  Device& device_;
  const AssetPrimitive primitive_;
  const LodKeys keys_;
  std::vector<std::uint32_t> vertex_chart_;
  std::uint32_t vertex_count_ = 0;
  std::size_t capacity_ = 0;
  glm::vec3 center_{0.0f};
  float radius_ = 1.0f;
  Buffer vertices_;
  std::array<Slot, kSlots> slots_;

  // Render thread only.
  int front_ = -1;
  struct Retiring {
    int slot;
    FrameTicket last_frame;
  };
  std::vector<Retiring> retiring_;
  ShownConnectivity shown_;

  // Shared. published_: the slot the worker published and the render thread
  // has not taken (-1: none); release store / acquire exchange.
  std::atomic<int> published_{-1};
  mutable std::mutex mutex_;  // guards everything below; never held while CGAL runs
  std::condition_variable cv_;
  std::optional<Request> pending_;
  std::vector<int> free_;
  std::uint64_t next_request_ = 0;
  bool stop_ = false;
  std::optional<Error> error_;
  RebuildStats stats_;

  std::thread worker_;  // last: started after everything above exists
};

/// One frame of RT meshes: update() of each at the frame boundary, then one
/// frame drawing each one's shown connectivity at its shown selection's
/// morph t. Render thread, outside a frame.
Result<DrawResult> draw_instances(Renderer& renderer, OffscreenTarget& target,
                                  std::span<RtMeshInstance* const> instances, const DrawParams& params);
inline Result<DrawResult> draw_instance(Renderer& renderer, OffscreenTarget& target, RtMeshInstance& instance,
                                        const DrawParams& params) {
  RtMeshInstance* one = &instance;
  return draw_instances(renderer, target, std::span<RtMeshInstance* const>(&one, 1), params);
}

}  // namespace rtm::engine
