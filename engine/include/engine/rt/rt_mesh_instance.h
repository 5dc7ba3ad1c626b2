// engine/rt_mesh_instance.h — an RT mesh on the GPU: static vertices and
// connectivity that a job on the application's RebuildScheduler rebuilds for
// the newest Selection,
// in rotating index slots (docs/DESIGN.md "Runtime and threading"; paper §IV: the regular
// triangulation of the kept weighted uv points, rebuilt on the fly).
//
// Buffers. One static vertex buffer (MeshVertex: position, morph target,
// normal, target normal, chart id) and three host-visible index buffers, the
// slots. The render thread draws the *front* slot. The rebuild job writes only a
// *free* slot: one that is neither shown, nor published and waiting, nor read
// by a frame still in flight. The rebuild is a job, never a thread of its
// own: post() kicks the instance's SerialTask on the scheduler (runtime/
// scheduler.h), which runs it on the scheduler's executor — a pool shared by
// every instance, or the host engine's job system — one job per instance at a
// time. Protocol of the job:
//            take the newest request (mutex, a few instructions)
//            -> the change list + rtm::PrimitiveRebuilder::rebuild (no lock
//               held; only the vertices whose kept flag changed are inserted
//               or removed, charts in parallel on the same executor; the
//               index list is one pool patched in place)
//            -> take a free slot; if there is none, keep the result and end
//               the job (update() kicks the task again when it frees one)
//            -> replay into its mapped memory only the triangles written
//               since that slot was last written (each slot remembers the
//               index list's generation it holds), flush
//            -> publish: published_.exchange(slot, release)
//   render thread, at a frame boundary (update()):
//            published_.exchange(-1, acquire) -> that slot becomes the front;
//            the old front is retired with the ticket of the last frame that
//            may read it (Device::frame_number()) and becomes free once
//            Device::is_complete(ticket) — the same fences that the per-frame
//            deletion lists wait for.
// Requests coalesce: post() overwrites a request no job has taken
// yet (newest wins). Index upload: where the host-visible memory the slots
// live in is also device-local (lavapipe, integrated GPUs, resizable BAR) the
// job's writes are what the GPU reads (flushed on non-coherent memory).
// Elsewhere (IndexUpload::staging, chosen from the memory properties) each
// slot also has a device-local index buffer: the host-visible one is its
// staging copy, and update() submits a transfer of the changed ranges
// (region copies + barrier to index reads) when it swaps the slot in; the slot is free again once both that
// transfer and the last frame that drew it have completed.
//
// Morph: positions are drawn at the morph t of the *shown* connectivity (each
// slot carries the Selection it was built for), never at a newer t, so no
// triangle folds (docs/DESIGN.md "Morphing").
//
// Threads (bgfx style; each function names who may call it; the rebuild job
// runs on the scheduler's threads):
//   any thread     post(), latest_request(), stats()
//   render thread  the thread that runs the Device's frames: update(),
//                  shown(), draw_view(), wait_shown(), draw_instance()
//   owner          create() and destruction, with no other call in progress;
//                  destruction waits for a running job and retires every
//                  buffer. The scheduler must outlive the instance.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/buffer.h"
#include "engine/gpu/device.h"
#include "engine/render/pipeline.h"
#include "engine/render/renderer.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/result.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/scheduler.h"
#include "rt_mesh/runtime/selection.h"

namespace rtm::engine {

/// The static vertices of a primitive (rtm::vertex_data) as the mesh
/// pipeline reads them. Any thread.
std::vector<MeshVertex> rt_mesh_vertices(const AssetPrimitive& primitive);
/// A morph's path offsets per vertex (MeshDraw::path), or empty when it has
/// none (not a morph, or path_keys 0). Any thread.
std::vector<MeshPath> rt_mesh_path(const AssetPrimitive& primitive);

/// The checks every GPU holder of a primitive makes before trusting it:
/// charts present, vertex count in range, every chart vertex in range. The
/// message starts with `who`. Any thread.
Status check_rt_primitive(const AssetPrimitive& primitive, const std::string& who);
/// Bounding sphere (box centre; radius 1 when empty) of the chart vertices.
void chart_bounds(const AssetPrimitive& primitive, std::span<const MeshVertex> vertices, glm::vec3& center,
                  float& radius);

/// Tells `log` (null: stderr) that `who`'s primitive `name` falls back to its
/// stored full-detail triangles, and why. Any thread (log must be thread-safe).
void report_fallback(const std::function<void(const std::string&)>& log, const std::string& who,
                     const std::string& name, const std::string& why);

/// How the index slots reach the GPU (see the header comment).
enum class IndexUpload {
  automatic,  ///< staging when host-visible memory is not device-local, else direct
  direct,     ///< the GPU reads the host-visible slot (lavapipe)
  staging,    ///< a device-local buffer per slot, filled by a transfer
};

struct RtMeshInstanceCreateInfo {
  /// Built and shown before create() returns.
  Selection initial{};
  /// Where rebuilds run; null: RebuildScheduler::shared(). Must outlive the
  /// instance.
  RebuildScheduler* scheduler = nullptr;
  IndexUpload index_upload = IndexUpload::automatic;
  /// Untrusted assets: verify every chart's full-detail rebuild against the
  /// stored triangles at creation (verify_charts, O(charts' size)); on a
  /// mismatch the instance draws its stored triangles (fallback) from the start.
  bool verify = false;
  /// Told once, from the rebuild job's thread, when the instance falls back to
  /// its stored full-detail triangles (PrimitiveRebuilder::fallback): the
  /// reason. Null: one line on stderr. Must be thread-safe.
  std::function<void(const std::string&)> log = {};
};

/// The connectivity the render thread draws now.
struct ShownConnectivity {
  Selection selection{};
  std::uint64_t request = 0;  ///< the post() id it answers
  std::uint32_t index_count = 0;
  VkBuffer indices = VK_NULL_HANDLE;
  /// The index list as the rebuild job wrote it (the slot's host-visible
  /// memory: what the GPU reads, or its staging copy): for CPU-side use of
  /// the shown connectivity (picking,
  /// collision, checks). Stable until the next update() of the render thread.
  std::span<const std::uint32_t> host_indices;
};

struct RebuildStats {
  std::uint64_t rebuilds = 0;        ///< requests rebuilt (coalesced ones not counted)
  std::uint64_t charts_rebuilt = 0;  ///< charts recomputed over all rebuilds
  std::size_t last_charts_rebuilt = 0;
  double last_seconds = 0;           ///< kept set + rebuild + write, last request (not the wait for a slot)
  double total_seconds = 0;
  double last_rebuild_seconds = 0;   ///< of last_seconds: the change list and the rebuild
  double last_write_seconds = 0;     ///< of last_seconds: writing the slot (the changed ranges only)
  double total_rebuild_seconds = 0, total_write_seconds = 0;  ///< the same over all requests
  std::size_t last_vertices_changed = 0;  ///< kept flags that changed in the last request (LOD)
  std::size_t last_indices_written = 0;   ///< indices the last write copied into its slot
  std::uint64_t swaps = 0;           ///< publishes the render thread swapped in
  /// The asset's connectivity data failed a check (at creation with verify, or
  /// in a rebuild): the instance draws its stored full-detail triangles.
  bool fallback = false;
  std::string fallback_reason;
};

class RtMeshInstance {
 public:
  /// Uploads the static vertices, allocates both index slots
  /// (index_capacity) and waits until the initial selection is built (on the
  /// scheduler) and shown. Owner thread; the Device must be outside a
  /// frame and outlive the instance. The primitive is moved in.
  static Result<std::unique_ptr<RtMeshInstance>> create(Device& device, AssetPrimitive primitive,
                                                        const RtMeshInstanceCreateInfo& info = {});
  /// Cancels the rebuild task (waits for a running job), then retires every
  /// buffer through the Device. Owner thread, no other call in progress.
  ~RtMeshInstance();
  RtMeshInstance(const RtMeshInstance&) = delete;
  RtMeshInstance& operator=(const RtMeshInstance&) = delete;

  /// Asks for connectivity for `selection`; replaces a request no job has
  /// taken yet (newest wins). Returns its id (increasing from 1). Any thread.
  std::uint64_t post(const Selection& selection);
  /// The id of the newest post(). Any thread.
  std::uint64_t latest_request() const;

  /// Frame boundary: frees retired slots whose last frame has completed and
  /// swaps in a published slot. Returns whether the shown connectivity
  /// changed, or the rebuild job's error (re-raised here, Filament style).
  /// Render thread, outside a Device frame.
  Result<bool> update();
  /// The shown connectivity (valid until the next update()). Render thread.
  const ShownConnectivity& shown() const { return shown_; }
  /// Vertex and front index buffer for Renderer::draw. Render thread.
  /// morph_t is the shown selection's t. Render thread.
  MeshDraw draw_view() const {
    return {vertices_.vk(), shown_.indices, shown_.index_count, shown_.selection.morph_t, shown_model(), material_,
            flat_normals_, path_keys_, path_keys_ ? path_.vk() : VK_NULL_HANDLE};
  }
  /// What draw_view() draws with: the node's world matrix and the material
  /// (null: the engine's grey). Render thread; the material must outlive the
  /// frames that draw it.
  void set_model(const glm::mat4& model) { model_ = model; }
  /// The model matrix at the shown t: the node's, times a morph's end pose
  /// at t (asset/morph.h similarity_at; t = 1 is the destination as given).
  glm::mat4 shown_model() const;
  void set_material(const Material* material) { material_ = material; }
  /// Blocks until a buffer answering `request` or a newer one is shown,
  /// waiting for frames in flight where a slot is still retiring. Fails on
  /// the rebuild's error or after `timeout`. Render thread, outside a frame.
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
  /// Whether the slots are copied into device-local buffers (IndexUpload).
  bool staged() const { return staged_; }

 private:
  struct Slot {
    Buffer buffer;  // host-visible: written by the job
    Buffer gpu;     // staging mode: device-local, what frames read
    FrameTicket copy = 0;  // staging mode: the transfer that filled `gpu`
    // Written by the rebuild job while it owns the slot; read by the render
    // thread after acquiring the publish.
    std::uint32_t count = 0;
    Selection selection{};
    std::uint64_t request = 0;
    // The rebuilder's index-list generation the slot holds (0: never
    // written), and the index ranges its last write changed (the staging
    // path copies exactly those into `gpu`).
    std::uint64_t generation = 0;
    std::vector<IndexRange> dirty;
  };
  struct Request {
    Selection selection;
    std::uint64_t id = 0;
  };
  // Three slots: the one shown, the one the frames still in flight read
  // after a swap (kFramesInFlight = 2: it retires until the older frame
  // completes), and one the rebuild job can write at once. With two, the job
  // of a change posted just after a swap waits for that retirement, and the
  // change shows a frame later (engine_bench: 3 frames instead of 2).
  static constexpr int kSlots = 3;

  RtMeshInstance(Device& device, AssetPrimitive primitive, RebuildScheduler& scheduler);
  void step();  // the rebuild job (SerialTask)

  Device& device_;
  const AssetPrimitive primitive_;
  const LodKeys keys_;
  std::uint32_t vertex_count_ = 0;
  std::size_t capacity_ = 0;
  glm::vec3 center_{0.0f};
  float radius_ = 1.0f;
  Buffer vertices_;
  glm::mat4 model_{1.0f};
  const Material* material_ = nullptr;
  bool flat_normals_ = false;  // a glTF primitive without NORMAL (VertexData::flat_normals)
  uint32_t path_keys_ = 0;  // the morph's path keys (MorphMesh::path_keys) when it has a path buffer
  Buffer path_;             // its offsets, one MeshPath per vertex (morphs with a path only)
  std::array<Slot, kSlots> slots_;
  bool staged_ = false;

  // Render thread only.
  int front_ = -1;
  struct Retiring {
    int slot;
    FrameTicket last_frame;
    FrameTicket copy;  // staging mode: the slot's transfer (0: none)
  };
  std::vector<Retiring> retiring_;
  ShownConnectivity shown_;

  // The rebuild job's own (one job at a time): the rebuilder and a result
  // built but not yet written because no slot was free.
  RebuildScheduler& scheduler_;
  std::unique_ptr<PrimitiveRebuilder> rebuilder_;
  struct Built {
    Request request;
    std::size_t charts_rebuilt = 0;
    std::size_t vertices_changed = 0;
    std::uint64_t generation = 0;  // the index list's, closed by the rebuild
    double seconds = 0;
  };
  std::optional<Built> built_;

  // Shared. published_: the slot the job published and the render thread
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
  std::function<void(const std::string&)> log_;  // RtMeshInstanceCreateInfo::log

  SerialTask task_;  // last: cancelled first, before anything above goes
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
