// The whole bake of one primitive (bake/primitive.h).
#include "rt_mesh/bake/primitive.h"

#include <chrono>

#include "rt_mesh/bake/lod_error.h"
#include "rt_mesh/bake/lod_keys.h"
#include "rt_mesh/bake/subdiv.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"

namespace rtm {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

Result<BakedMesh> bake_primitive(SourcePrimitive& primitive, const PrimitiveBakeOptions& options,
                                 PrimitiveBakeReport* report) {
  PrimitiveBakeReport local;
  PrimitiveBakeReport& rep = report ? *report : local;
  rep = {};
  auto stage = [&](const char* name) {
    if (options.bake.progress) options.bake.progress({name, 0, 0});
  };
  stage("weld");
  const auto t_weld = Clock::now();
  Mesh mesh = welded_mesh(primitive);
  const bool manifold = !options.repair || check_manifold(mesh, true);
  rep.weld_seconds = since(t_weld);
  if (!manifold) {
    stage("repair");
    if (primitive.gltf_mesh >= 0) return make_error("--repair is supported for .obj input only (it adds vertices)");
    const auto t = Clock::now();
    auto r = repair_manifold(mesh);
    if (!r) return r.error();
    // Split copies become new attribute vertices of the primitive.
    primitive.mesh.positions = r->mesh.positions;
    primitive.mesh.triangles = r->mesh.triangles;
    weld_identity(primitive);
    mesh = std::move(r->mesh);
    rep.repaired = true;
    rep.split_vertices = r->split_vertices, rep.dropped_faces = r->dropped_faces, rep.flipped_faces = r->flipped_faces;
    rep.repair_seconds = since(t);
  }
  LodKeys subdiv_keys;
  if (options.subdiv > 0) {
    if (primitive.gltf_mesh >= 0) return make_error("--subdiv is supported for .obj input only (it adds vertices)");
    stage("subdivision");
    const auto t = Clock::now();
    auto r = loop_subdivide(mesh, options.subdiv);
    if (!r) return r.error();
    // The refined limit mesh replaces the primitive (new attribute vertices).
    primitive.mesh = r->mesh;
    weld_identity(primitive);
    mesh = std::move(r->mesh);
    subdiv_keys = std::move(r->keys);
    rep.subdiv_seconds = since(t);
  }
  auto b = bake_mesh(mesh, options.bake, &rep.bake);
  if (!b) return b.error();
  // LOD keys, made crack-free for this bake's charts (charts in parallel).
  ThreadPool pool;
  stage("lod keys");
  auto tk = Clock::now();
  auto protect = [&](LodKeys& keys) {
    rep.lod_keys_seconds += since(tk);
    stage("key protection");
    const auto tp = Clock::now();
    protect_keys(*b, keys, {}, mesh.triangles, &pool);
    rep.protect_seconds += since(tp);
    tk = Clock::now();
  };
  b->lod_curvature = curvature_keys(mesh);
  protect(b->lod_curvature);
  if (!options.roi.empty()) {
    auto k = roi_keys(mesh, options.roi);
    if (!k) return k.error();
    b->lod_roi = std::move(k.value());
    protect(b->lod_roi);
  }
  if (!subdiv_keys.empty()) {
    b->lod_subdiv = std::move(subdiv_keys);
    protect(b->lod_subdiv);
  }
  rep.lod_keys_seconds += since(tk);
  // The error-driven removal order and its per-vertex errors.
  stage("removal order");
  const auto tg = Clock::now();
  auto order = removal_order(mesh, *b);
  if (!order) return order.error();
  b->lod_greedy = std::move(order->keys);
  b->lod_error = std::move(order->error);
  rep.greedy_removed = order->removed, rep.greedy_kept = order->kept;
  rep.lod_greedy_seconds = since(tg);
  const std::vector<std::uint8_t> used = used_vertices(mesh);
  for (std::uint8_t u : used) rep.vertices += u;
  rep.triangles = mesh.triangles.size();
  return b;
}

}  // namespace rtm
