// RtMeshInstance: static vertices, a worker that rebuilds connectivity for the
// newest Selection, two index slots swapped at frame boundaries.
#include "engine/rt_mesh_instance.h"

#include "rt_mesh/lod.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rtm::engine {

namespace {

constexpr double kPi = 3.14159265358979323846;

glm::dvec3 dv(const Vec3& p) { return {p.x, p.y, p.z}; }

// The asset's own curvature keys when BakedMesh has them (another issue adds
// lod_curvature); a requires-expression must sit in a template to be SFINAE.
template <class B>
std::span<const float> asset_curvature_keys(const B& baked) {
  if constexpr (requires { baked.lod_curvature; }) {
    return std::span<const float>(baked.lod_curvature);
  } else {
    return {};
  }
}

std::uint32_t spread(std::uint32_t v) {  // a fixed integer hash: ties break without spatial bias
  v ^= v >> 16;
  v *= 0x7feb352du;
  v ^= v >> 15;
  v *= 0x846ca68bu;
  v ^= v >> 16;
  return v;
}

}  // namespace

// ---------------------------------------------------------------- static data

LodKeys lod_keys(const AssetPrimitive& primitive) {
  const std::size_t n = primitive.source.mesh.positions.size();
  if (auto k = asset_curvature_keys(primitive.baked); k.size() == n) return LodKeys(k.begin(), k.end());

  // Angle defect (discrete Gaussian curvature, Descartes): 2*pi minus the
  // angles around an interior vertex, pi minus them on a mesh boundary.
  const Mesh welded = welded_mesh(primitive.source);
  std::vector<double> angle(n, 0.0);
  std::vector<std::uint8_t> used(n, 0);
  for (const Tri& t : welded.triangles)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      if (a >= n || b >= n || c >= n) continue;
      const glm::dvec3 u = dv(welded.positions[b]) - dv(welded.positions[a]);
      const glm::dvec3 w = dv(welded.positions[c]) - dv(welded.positions[a]);
      const double lu = glm::length(u), lw = glm::length(w);
      if (lu > 0 && lw > 0) angle[a] += std::acos(std::clamp(glm::dot(u, w) / (lu * lw), -1.0, 1.0));
      used[a] = 1;
    }
  // A vertex is on a mesh boundary iff its fan is open: a closed fan has as
  // many distinct neighbours as faces.
  std::vector<std::vector<std::uint32_t>> nbr(n);
  std::vector<int> faces(n, 0);
  for (const Tri& t : welded.triangles)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = t[i];
      if (a >= n) continue;
      ++faces[a];
      nbr[a].push_back(t[(i + 1) % 3]);
      nbr[a].push_back(t[(i + 2) % 3]);
    }
  std::vector<double> defect(n, 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    auto& nb = nbr[v];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    const bool boundary = nb.size() != std::size_t(faces[v]);
    defect[v] = std::abs((boundary ? kPi : 2 * kPi) - angle[v]);
  }

  std::vector<std::uint32_t> order;
  for (std::uint32_t v = 0; v < n; ++v)
    if (used[v]) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (defect[a] != defect[b]) return defect[a] < defect[b];
    return spread(a) < spread(b);
  });
  LodKeys keys(n, 0.0f);
  const double m = static_cast<double>(order.size());
  for (std::size_t r = 0; r < order.size(); ++r) keys[order[r]] = static_cast<float>((static_cast<double>(r) + 1) / m);
  const auto& weld = primitive.source.weld;
  if (weld.size() == n)
    for (std::size_t v = 0; v < n; ++v)
      if (weld[v] < n) keys[v] = keys[weld[v]];
  return keys;
}

std::vector<std::uint8_t> kept_for_selection(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection) {
  return kept_vertices(primitive.baked, keys, selection.level);
}

namespace {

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

}  // namespace

std::vector<MeshVertex> rt_mesh_vertices(const AssetPrimitive& primitive) {
  const auto& src = primitive.source;
  const std::size_t n = src.mesh.positions.size();
  const Mesh welded = welded_mesh(src);
  std::vector<glm::dvec3> normal(n, glm::dvec3(0.0));
  for (const Tri& t : welded.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const glm::dvec3 a = dv(welded.positions[t[0]]), b = dv(welded.positions[t[1]]), c = dv(welded.positions[t[2]]);
    const glm::dvec3 an = glm::cross(b - a, c - a);  // length = 2 * area: area weighting
    for (auto v : t) normal[v] += an;
  }
  const auto& weld = src.weld;
  const std::vector<std::uint32_t> chart = vertex_charts(primitive);
  std::vector<MeshVertex> out(n);
  if (primitive.morph && primitive.morph->position0.size() == n) {
    // Morph asset: the destination end is glTF morph target 0 (DESIGN.md
    // "Morphing": positions are interpolated on the GPU).
    const MorphMesh& m = *primitive.morph;
    const std::vector<Vec3> n0 = morph_vertex_normals(m, false), n1 = morph_vertex_normals(m, true);
    for (std::size_t v = 0; v < n; ++v) {
      MeshVertex& mv = out[v];
      mv.position = glm::vec3(dv(src.mesh.positions[v]));
      mv.target = glm::vec3(dv(m.position1[v]));
      mv.normal = glm::vec3(dv(n0[v]));
      mv.target_normal = glm::vec3(dv(n1[v]));
      mv.chart = chart[v];
    }
    return out;
  }
  for (std::size_t v = 0; v < n; ++v) {
    const std::size_t rep = weld.size() == n && weld[v] < n ? weld[v] : v;
    const glm::dvec3 nd = normal[rep];
    const double len = glm::length(nd);
    MeshVertex& mv = out[v];
    mv.position = glm::vec3(dv(src.mesh.positions[v]));
    mv.target = mv.position;  // no morph target in the asset yet: t changes nothing
    mv.normal = len > 0 ? glm::vec3(nd / len) : glm::vec3(0.0f, 0.0f, 1.0f);
    mv.target_normal = mv.normal;
    mv.chart = chart[v];
  }
  return out;
}

std::size_t index_capacity(const BakedMesh& baked) {
  std::size_t tris = 0;
  for (const BakedChart& c : baked.charts)
    if (c.vertices.size() >= 3) tris += 2 * c.vertices.size() - 5;
  return std::max<std::size_t>(3, 3 * tris);
}

std::size_t index_capacity(const AssetPrimitive& primitive) {
  if (!primitive.morph) return index_capacity(primitive.baked);
  std::size_t tris = 0;
  for (const MorphChart& c : primitive.morph->charts)
    if (c.vertices.size() >= 3) tris += 2 * c.vertices.size() - 5;
  return std::max<std::size_t>(3, 3 * tris);
}

std::vector<std::vector<Tri>> morph_selection_triangles(const AssetPrimitive& primitive, const Selection& selection) {
  return morph_chart_triangles(*primitive.morph, std::clamp(double(selection.morph_t), 0.0, 1.0));
}

std::size_t assemble_indices(std::span<const std::vector<Tri>> per_chart, std::span<const std::uint32_t> vertex_chart,
                             std::span<std::uint32_t> out) {
  std::size_t k = 0;
  for (std::size_t c = 0; c < per_chart.size(); ++c)
    for (const Tri& t : per_chart[c]) {
      int first = 0;
      for (int i = 0; i < 3; ++i)
        if (t[i] < vertex_chart.size() && vertex_chart[t[i]] == c) {
          first = i;
          break;
        }
      out[k++] = t[first];
      out[k++] = t[(first + 1) % 3];
      out[k++] = t[(first + 2) % 3];
    }
  return k;
}

std::vector<std::uint32_t> reference_indices(const AssetPrimitive& primitive, std::span<const float> keys,
                                             const Selection& selection) {
  std::vector<std::uint32_t> out(index_capacity(primitive));
  if (primitive.morph) {
    out.resize(assemble_indices(morph_selection_triangles(primitive, selection), vertex_charts(primitive), out));
    return out;
  }
  ChartRebuilder rebuilder(primitive.baked);
  rebuilder.rebuild(kept_for_selection(primitive, keys, selection));
  out.resize(assemble_indices(rebuilder.chart_triangles(), vertex_charts(primitive), out));
  return out;
}

// ---------------------------------------------------------------- instance

RtMeshInstance::RtMeshInstance(Device& device, AssetPrimitive primitive)
    : device_(device), primitive_(std::move(primitive)), keys_(lod_keys(primitive_)) {}

Result<std::unique_ptr<RtMeshInstance>> RtMeshInstance::create(Device& device, AssetPrimitive primitive,
                                                               const RtMeshInstanceCreateInfo& info) {
  if (device.in_frame()) return make_error("RtMeshInstance::create: a Device frame is open");
  if (primitive.baked.charts.empty()) return make_error("RtMeshInstance::create: the primitive has no charts");
  const std::size_t n = primitive.source.mesh.positions.size();
  if (n == 0 || n > UINT32_MAX) return make_error("RtMeshInstance::create: vertex count out of range");
  for (std::size_t c = 0; c < primitive.baked.charts.size(); ++c)
    for (std::uint32_t v : primitive.baked.charts[c].vertices)
      if (v >= n)
        return make_error("RtMeshInstance::create: chart " + std::to_string(c) + ": vertex " + std::to_string(v) +
                          " out of range (" + std::to_string(n) + " vertices)");

  std::unique_ptr<RtMeshInstance> inst(new RtMeshInstance(device, std::move(primitive)));
  const AssetPrimitive& p = inst->primitive_;
  inst->vertex_count_ = static_cast<std::uint32_t>(n);
  inst->vertex_chart_ = vertex_charts(p);
  const std::vector<MeshVertex> vertices = rt_mesh_vertices(p);

  // Bounding sphere (box center; enough to fit a camera) of the chart vertices.
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const BakedChart& c : p.baked.charts)
    for (std::uint32_t v : c.vertices) lo = glm::min(lo, vertices[v].position), hi = glm::max(hi, vertices[v].position);
  inst->center_ = (lo + hi) * 0.5f;
  float r = 0.0f;
  for (const BakedChart& c : p.baked.charts)
    for (std::uint32_t v : c.vertices) r = std::max(r, glm::length(vertices[v].position - inst->center_));
  inst->radius_ = r > 0 ? r : 1.0f;

  auto vb = device.create_buffer({vertices.size() * sizeof(MeshVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                  MemoryUsage::upload, vertices.data()});
  if (!vb) return vb.error();
  inst->vertices_ = std::move(vb).value();
  inst->capacity_ = engine::index_capacity(p);
  for (int s = 0; s < kSlots; ++s) {
    auto ib = device.create_buffer(
        {inst->capacity_ * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, MemoryUsage::upload, nullptr});
    if (!ib) return ib.error();
    if (!ib->mapped()) return make_error("RtMeshInstance::create: index buffer memory is not host-visible");
    inst->slots_[s].buffer = std::move(ib).value();
    inst->free_.push_back(kSlots - 1 - s);  // slot 0 is taken first
  }
  inst->worker_ = std::thread([raw = inst.get()] { raw->run(); });
  const std::uint64_t first = inst->post(info.initial);
  if (Status s = inst->wait_shown(first); !s) return s.error();  // the destructor joins the worker
  return inst;
}

RtMeshInstance::~RtMeshInstance() { stop_worker(); }

void RtMeshInstance::stop_worker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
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
  cv_.notify_all();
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

void RtMeshInstance::run() {
  try {
    ChartRebuilder rebuilder(primitive_.baked);
    for (;;) {
      Request req;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [&] { return stop_ || pending_.has_value(); });
        if (stop_) return;
        req = *pending_;
        pending_.reset();
      }
      const auto t0 = std::chrono::steady_clock::now();
      // CGAL runs here, with no lock held.
      std::vector<std::vector<Tri>> morph_tris;
      if (primitive_.morph) {
        morph_tris = morph_selection_triangles(primitive_, req.selection);  // every chart moves with t
      } else {
        rebuilder.rebuild(kept_for_selection(primitive_, keys_, req.selection));
      }
      const std::vector<std::vector<Tri>>& per_chart = primitive_.morph ? morph_tris : rebuilder.chart_triangles();
      const std::size_t charts_rebuilt = primitive_.morph ? per_chart.size() : rebuilder.last_rebuilt_charts();
      int slot;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [&] { return stop_ || !free_.empty(); });
        if (stop_) return;
        slot = free_.back();
        free_.pop_back();
      }
      // The slot is ours: not shown, not published, no frame in flight reads it.
      Slot& s = slots_[static_cast<std::size_t>(slot)];
      std::size_t count = 0;
      for (const auto& tris : per_chart) count += 3 * tris.size();
      if (count > capacity_)  // impossible by index_capacity's bound; a programmer error if it happens
        throw std::runtime_error("rebuild produced " + std::to_string(count) + " indices, capacity " +
                                 std::to_string(capacity_));
      std::span<std::uint32_t> dst(static_cast<std::uint32_t*>(s.buffer.mapped()), capacity_);
      s.count = static_cast<std::uint32_t>(assemble_indices(per_chart, vertex_chart_, dst));
      s.buffer.flush();
      s.selection = req.selection;
      s.request = req.id;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      {
        std::lock_guard lock(mutex_);
        stats_.rebuilds++;
        stats_.last_charts_rebuilt = charts_rebuilt;
        stats_.charts_rebuilt += charts_rebuilt;
        stats_.last_seconds = seconds;
        stats_.total_seconds += seconds;
        // The release half publishes the slot's contents to update()'s acquire.
        const int prev = published_.exchange(slot, std::memory_order_acq_rel);
        if (prev >= 0) free_.push_back(prev);  // published but never taken: never drawn
      }
      cv_.notify_all();
    }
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
  // Retired slots whose last reader has completed become free for the worker.
  bool freed = false;
  for (std::size_t i = 0; i < retiring_.size();) {
    if (device_.is_complete(retiring_[i].last_frame)) {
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
  if (freed) cv_.notify_all();

  const int s = published_.exchange(-1, std::memory_order_acquire);
  if (s < 0) return false;
  if (front_ >= 0) retiring_.push_back({front_, device_.frame_number()});  // frames up to now may read it
  front_ = s;
  const Slot& slot = slots_[static_cast<std::size_t>(s)];
  shown_.selection = slot.selection;
  shown_.request = slot.request;
  shown_.index_count = slot.count;
  shown_.indices = slot.buffer.vk();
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
    // A retiring slot may be the one the worker waits for: finish its frames.
    if (!retiring_.empty()) {
      for (const Retiring& r : retiring_)
        if (Status st = device_.wait(r.last_frame); !st) return st;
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
