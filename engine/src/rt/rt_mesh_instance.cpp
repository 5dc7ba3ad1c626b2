// RtMeshInstance: static vertices, a rebuild job (on the scheduler) that rebuilds connectivity for the
// newest Selection, two index slots swapped at frame boundaries.
#include "engine/rt/rt_mesh_instance.h"

#include <cstdio>

#include "rt_mesh/runtime/verify.h"

#include "rt_mesh/runtime/indices.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/vertex_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rtm::engine {

namespace {

glm::vec3 fv(const Vec3& p) { return glm::vec3(glm::dvec3(p.x, p.y, p.z)); }

}  // namespace

std::vector<MeshVertex> rt_mesh_vertices(const AssetPrimitive& primitive) {
  const VertexData d = vertex_data(primitive);
  std::vector<MeshVertex> out(d.position.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    MeshVertex& mv = out[v];
    mv.position = fv(d.position[v]);
    mv.target = fv(d.target[v]);
    mv.normal = fv(d.normal[v]);
    mv.target_normal = fv(d.target_normal[v]);
    mv.chart = d.chart[v];
    if (!d.texcoord.empty()) mv.uv = {d.texcoord[2 * v], d.texcoord[2 * v + 1]};
    if (!d.color.empty()) mv.color = {d.color[4 * v], d.color[4 * v + 1], d.color[4 * v + 2], d.color[4 * v + 3]};
  }
  return out;
}

std::vector<MeshPath> rt_mesh_path(const AssetPrimitive& primitive) {
  // The morph's offsets, key-major, regrouped per vertex (zero beyond its keys).
  if (!primitive.morph) return {};
  const MorphMesh& m = *primitive.morph;
  const std::size_t n = primitive.source.mesh.positions.size();
  if (m.path_keys == 0 || m.position0.size() != n || m.path_offsets.size() != std::size_t(m.path_keys) * n) return {};
  std::vector<MeshPath> out(n);
  for (std::size_t k = 0; k < m.path_keys; ++k)
    for (std::size_t v = 0; v < n; ++v) out[v].offset[k] = fv(m.path_offsets[k * n + v]);
  return out;
}

Status check_rt_primitive(const AssetPrimitive& primitive, const std::string& who) {
  if (primitive.baked.charts.empty()) return make_error(who + ": the primitive has no charts");
  const std::size_t n = primitive.source.mesh.positions.size();
  if (n == 0 || n > UINT32_MAX) return make_error(who + ": vertex count out of range");
  for (std::size_t c = 0; c < primitive.baked.charts.size(); ++c)
    for (std::uint32_t v : primitive.baked.charts[c].vertices)
      if (v >= n)
        return make_error(who + ": chart " + std::to_string(c) + ": vertex " + std::to_string(v) + " out of range (" +
                          std::to_string(n) + " vertices)");
  return {};
}

void chart_bounds(const AssetPrimitive& primitive, std::span<const MeshVertex> vertices, glm::vec3& center,
                  float& radius) {
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const BakedChart& c : primitive.baked.charts)
    for (std::uint32_t v : c.vertices) lo = glm::min(lo, vertices[v].position), hi = glm::max(hi, vertices[v].position);
  center = lo.x <= hi.x ? (lo + hi) * 0.5f : glm::vec3(0.0f);
  float r = 0.0f;
  for (const BakedChart& c : primitive.baked.charts)
    for (std::uint32_t v : c.vertices) r = std::max(r, glm::length(vertices[v].position - center));
  radius = r > 0 ? r : 1.0f;
}

void report_fallback(const std::function<void(const std::string&)>& log, const std::string& who,
                     const std::string& name, const std::string& why) {
  const std::string msg =
      who + ": " + name + ": its connectivity data failed a check (" + why + "): drawing its stored full-detail triangles";
  if (log)
    log(msg);
  else
    std::fprintf(stderr, "%s\n", msg.c_str());
}

// ---------------------------------------------------------------- instance

glm::mat4 RtMeshInstance::shown_model() const {
  if (!primitive_.morph || primitive_.morph->end_pose.identity()) return model_;
  const Similarity s = similarity_at(primitive_.morph->end_pose, double(shown_.selection.morph_t));
  glm::mat4 pose(1.0f);  // column-major: pose[column][row]
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose[c][r] = float(s.scale * s.rotation[std::size_t(3 * r + c)]);
    pose[3][r] = float(s.translation[std::size_t(r)]);
  }
  return model_ * pose;
}

RtMeshInstance::RtMeshInstance(Device& device, AssetPrimitive primitive, RebuildScheduler& scheduler)
    : device_(device),
      primitive_(std::move(primitive)),
      keys_(primitive_keys(primitive_)),
      scheduler_(scheduler),
      task_(scheduler, [this] { step(); }) {}

Result<std::unique_ptr<RtMeshInstance>> RtMeshInstance::create(Device& device, AssetPrimitive primitive,
                                                               const RtMeshInstanceCreateInfo& info) {
  if (device.in_frame()) return make_error("RtMeshInstance::create: a Device frame is open");
  if (Status s = check_rt_primitive(primitive, "RtMeshInstance::create"); !s) return s.error();
  const std::size_t n = primitive.source.mesh.positions.size();

  RebuildScheduler& scheduler = info.scheduler ? *info.scheduler : RebuildScheduler::shared();
  std::unique_ptr<RtMeshInstance> inst(new RtMeshInstance(device, std::move(primitive), scheduler));
  const AssetPrimitive& p = inst->primitive_;
  inst->vertex_count_ = static_cast<std::uint32_t>(n);
  const std::vector<MeshVertex> vertices = rt_mesh_vertices(p);
  inst->flat_normals_ = draws_flat_normals(p);
  if (const std::vector<MeshPath> path = rt_mesh_path(p); !path.empty()) {
    auto pb = device.create_buffer({path.size() * sizeof(MeshPath), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryUsage::upload,
                                    path.data()});
    if (!pb) return pb.error();
    inst->path_ = std::move(pb).value();
    inst->path_keys_ = p.morph->path_keys;
  }

  chart_bounds(p, vertices, inst->center_, inst->radius_);  // enough to fit a camera

  auto vb = device.create_buffer({vertices.size() * sizeof(MeshVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                  MemoryUsage::upload, vertices.data()});
  if (!vb) return vb.error();
  inst->vertices_ = std::move(vb).value();
  inst->capacity_ = rtm::index_capacity(p);
  const VkDeviceSize bytes = inst->capacity_ * sizeof(std::uint32_t);
  for (int s = 0; s < kSlots; ++s) {
    auto ib = device.create_buffer(
        {bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::upload, nullptr});
    if (!ib) return ib.error();
    if (!ib->mapped()) return make_error("RtMeshInstance::create: index buffer memory is not host-visible");
    if (s == 0)
      inst->staged_ = info.index_upload == IndexUpload::staging ||
                      (info.index_upload == IndexUpload::automatic &&
                       !(ib->memory_flags() & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT));
    inst->slots_[s].buffer = std::move(ib).value();
    if (inst->staged_) {
      auto gpu = device.create_buffer(
          {bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::gpu_only, nullptr});
      if (!gpu) return gpu.error();
      inst->slots_[s].gpu = std::move(gpu).value();
    }
    inst->free_.push_back(kSlots - 1 - s);  // slot 0 is taken first
  }
  inst->rebuilder_ = std::make_unique<PrimitiveRebuilder>(inst->primitive_, inst->keys_);
  inst->log_ = info.log;
  if (info.verify && !p.morph) {
    const VerifyReport r = verify_charts(p.baked.charts, p.source.mesh.triangles, p.source.weld);
    if (!r.exact())
      inst->rebuilder_->force_fallback("verify: " + std::to_string(r.mismatched_triangles) +
                                       " full-detail triangles do not rebuild from the stored charts" +
                                       (r.bad_charts.empty() ? std::string()
                                                             : " (first: chart " + std::to_string(r.bad_charts[0]) + ")"));
  }
  const std::uint64_t first = inst->post(info.initial);
  if (Status s = inst->wait_shown(first); !s) return s.error();  // the destructor cancels the task
  return inst;
}

RtMeshInstance::~RtMeshInstance() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  task_.cancel();  // waits for a running job; a queued one will do nothing
  // Slots and the vertex buffer retire through the Device in their
  // destructors: frames in flight keep them until their fences signal.
}

std::uint64_t RtMeshInstance::post(const Selection& selection) {
  std::uint64_t id;
  {
    std::lock_guard lock(mutex_);
    id = ++next_request_;
    pending_ = Request{selection, id};  // newest wins
  }
  task_.kick();
  return id;
}

std::uint64_t RtMeshInstance::latest_request() const {
  std::lock_guard lock(mutex_);
  return next_request_;
}

RebuildStats RtMeshInstance::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void RtMeshInstance::step() {
  try {
    if (!built_) {
      Request req;
      {
        std::lock_guard lock(mutex_);
        if (stop_ || !pending_) return;
        req = *pending_;
        pending_.reset();
      }
      const auto t0 = std::chrono::steady_clock::now();
      rebuilder_->rebuild(req.selection, &scheduler_.executor());  // the kernels run here, with no lock held
      built_ = Built{req, rebuilder_->last_rebuilt_charts(), rebuilder_->last_changed_vertices(),
                     rebuilder_->publish(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
    }
    int slot;
    {
      std::lock_guard lock(mutex_);
      if (stop_ || free_.empty()) return;  // update() kicks the task again when it frees a slot
      slot = free_.back();
      free_.pop_back();
    }
    // The slot is ours: not shown, not published, no frame in flight reads it.
    const auto t0 = std::chrono::steady_clock::now();
    Slot& s = slots_[static_cast<std::size_t>(slot)];
    const std::size_t count = rebuilder_->index_count();
    if (count > capacity_)  // impossible by index_capacity's bound; a programmer error if it happens
      throw std::runtime_error("rebuild produced " + std::to_string(count) + " indices, capacity " +
                               std::to_string(capacity_));
    std::span<std::uint32_t> dst(static_cast<std::uint32_t*>(s.buffer.mapped()), capacity_);
    // Direct: what the GPU reads is this write. Staging: the slot's
    // device-local copy still lacks every write since its last transfer
    // (a published slot can be dropped untaken), so ranges accumulate until
    // update() transfers them.
    if (!staged_) s.dirty.clear();
    const std::size_t before = s.dirty.size();
    s.count = static_cast<std::uint32_t>(rebuilder_->copy_changes(s.generation, dst, s.dirty));
    if (s.dirty.size() > 4096) s.dirty.assign(1, IndexRange{0, s.count});  // many small writes: one copy
    s.generation = built_->generation;
    s.buffer.flush();
    // The journal must reach back to the older of the two slots.
    std::uint64_t oldest = s.generation;
    for (const Slot& other : slots_) oldest = std::min(oldest, other.generation);
    rebuilder_->trim(oldest);
    s.selection = built_->request.selection;
    s.request = built_->request.id;
    std::size_t written = 0;
    for (std::size_t k = before; k < s.dirty.size(); ++k) written += s.dirty[k].count;
    const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double seconds = built_->seconds + write_seconds;
    bool report = false;
    {
      std::lock_guard lock(mutex_);
      stats_.rebuilds++;
      stats_.last_charts_rebuilt = built_->charts_rebuilt;
      stats_.charts_rebuilt += built_->charts_rebuilt;
      stats_.last_seconds = seconds;
      stats_.total_seconds += seconds;
      stats_.last_rebuild_seconds = built_->seconds;
      stats_.last_write_seconds = write_seconds;
      stats_.total_rebuild_seconds += built_->seconds;
      stats_.total_write_seconds += write_seconds;
      stats_.last_vertices_changed = built_->vertices_changed;
      stats_.last_indices_written = written;
      if (!stats_.fallback && !rebuilder_->fallback().empty()) {
        stats_.fallback = true;
        stats_.fallback_reason = rebuilder_->fallback();
        report = true;
      }
      // The release half publishes the slot's contents to update()'s acquire.
      const int prev = published_.exchange(slot, std::memory_order_acq_rel);
      if (prev >= 0) free_.push_back(prev);  // published but never taken: never drawn
    }
    built_.reset();
    cv_.notify_all();
    if (report) report_fallback(log_, "rt mesh", primitive_.source.name, rebuilder_->fallback());
    // A post() while this job ran kicked the task: it runs again, after the
    // jobs queued before it (other instances get their turn).
  } catch (const std::exception& e) {
    {
      std::lock_guard lock(mutex_);
      error_ = make_error(std::string("rt mesh rebuild: ") + e.what());
    }
    cv_.notify_all();
  }
}

Result<bool> RtMeshInstance::update() {
  if (device_.in_frame()) return make_error("RtMeshInstance::update: call it between frames");
  {
    std::lock_guard lock(mutex_);
    if (error_) return *error_;
  }
  // Retired slots whose last reader has completed become free for the rebuild job.
  bool freed = false;
  for (std::size_t i = 0; i < retiring_.size();) {
    if (device_.is_complete(retiring_[i].last_frame) && device_.is_complete(retiring_[i].copy)) {
      {
        std::lock_guard lock(mutex_);
        free_.push_back(retiring_[i].slot);
      }
      retiring_.erase(retiring_.begin() + static_cast<std::ptrdiff_t>(i));
      freed = true;
    } else {
      ++i;
    }
  }
  if (freed) task_.kick();  // a result may be waiting for a slot

  const int s = published_.exchange(-1, std::memory_order_acquire);
  if (s < 0) return false;
  Slot& slot = slots_[static_cast<std::size_t>(s)];
  if (staged_) {
    // The transfer into the device-local buffer, submitted before any frame
    // that draws it; the barrier makes its writes visible to their index reads.
    auto cmd = device_.begin_frame();
    if (!cmd) {
      published_.store(s, std::memory_order_release);  // try again at the next update()
      return cmd.error();
    }
    // Only what the slot's write changed (its device-local copy held the
    // slot's previous contents).
    std::sort(slot.dirty.begin(), slot.dirty.end(), [](const IndexRange& a, const IndexRange& b) { return a.first < b.first; });
    std::vector<VkBufferCopy> regions;
    for (const IndexRange& r : slot.dirty) {
      const VkDeviceSize at = VkDeviceSize(r.first) * sizeof(std::uint32_t), end = at + VkDeviceSize(r.count) * sizeof(std::uint32_t);
      if (!regions.empty() && at <= regions.back().dstOffset + regions.back().size) {  // overlapping or adjacent: merge
        regions.back().size = std::max(regions.back().size, end - regions.back().dstOffset);
        continue;
      }
      regions.push_back({at, at, end - at});
    }
    slot.dirty.clear();
    if (!regions.empty()) vkCmdCopyBuffer(*cmd, slot.buffer.vk(), slot.gpu.vk(), std::uint32_t(regions.size()), regions.data());
    VkBufferMemoryBarrier barrier{};
    barrier.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_INDEX_READ_BIT;
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.buffer = slot.gpu.vk();
    barrier.offset = 0;
    barrier.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(*cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0, 0, nullptr, 1,
                         &barrier, 0, nullptr);
    auto ticket = device_.end_frame();
    if (!ticket) return ticket.error();
    slot.copy = *ticket;
  }
  if (front_ >= 0)  // frames up to now may read it
    retiring_.push_back({front_, device_.frame_number(), slots_[static_cast<std::size_t>(front_)].copy});
  front_ = s;
  shown_.selection = slot.selection;
  shown_.request = slot.request;
  shown_.index_count = slot.count;
  shown_.indices = staged_ ? slot.gpu.vk() : slot.buffer.vk();
  shown_.host_indices = {static_cast<const std::uint32_t*>(slot.buffer.mapped()), slot.count};
  {
    std::lock_guard lock(mutex_);
    stats_.swaps++;
  }
  return true;
}

Status RtMeshInstance::wait_shown(std::uint64_t request, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    auto u = update();
    if (!u) return u.error();
    if (shown_.request >= request) return {};
    // A retiring slot may be the one a built result waits for: finish its frames.
    if (!retiring_.empty()) {
      for (const Retiring& r : retiring_) {
        if (Status st = device_.wait(r.copy); !st) return st;
        if (Status st = device_.wait(r.last_frame); !st) return st;
      }
      continue;
    }
    std::unique_lock lock(mutex_);
    if (!cv_.wait_until(lock, deadline, [&] {
          return published_.load(std::memory_order_relaxed) >= 0 || error_.has_value() || stop_;
        }))
      return make_error("RtMeshInstance::wait_shown: request " + std::to_string(request) + " not shown after " +
                        std::to_string(timeout.count()) + " ms");
    if (stop_) return make_error("RtMeshInstance::wait_shown: the instance is stopping");
  }
}

Result<DrawResult> draw_instances(Renderer& renderer, OffscreenTarget& target,
                                  std::span<RtMeshInstance* const> instances, const DrawParams& params) {
  std::vector<MeshDraw> draws;
  for (RtMeshInstance* inst : instances) {
    auto u = inst->update();
    if (!u) return u.error();
    draws.push_back(inst->draw_view());
  }
  return renderer.draw(target, draws, params);
}

}  // namespace rtm::engine
