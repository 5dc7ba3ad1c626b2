// Loop subdivision and limit-surface curvature with OpenSubdiv (Far API).
// The only translation unit that includes OpenSubdiv.
#include "rt_mesh/bake/subdiv.h"

#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/keys.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#ifdef RTMESH_HAVE_OPENSUBDIV
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#endif

namespace rtm {

#ifndef RTMESH_HAVE_OPENSUBDIV
bool subdiv_available() { return false; }
Result<SubdivResult> loop_subdivide(const Mesh&, int, Executor*) {
  return make_error("subdiv: this build has no OpenSubdiv (install libosd-dev and reconfigure)");
}
#else
namespace {

using namespace OpenSubdiv;

struct P3 {
  double x = 0, y = 0, z = 0;
  void Clear(void* = nullptr) { x = y = z = 0; }
  void AddWithWeight(const P3& s, double w) { x += w * s.x, y += w * s.y, z += w * s.z; }
};
P3 sub(const P3& a, const P3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(const P3& a, const P3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
P3 cross(const P3& a, const P3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

std::unique_ptr<Far::TopologyRefiner> make_refiner(int nv, const std::vector<int>& counts, const std::vector<int>& idx) {
  Far::TopologyDescriptor desc;
  desc.numVertices = nv;
  desc.numFaces = int(counts.size());
  desc.numVertsPerFace = counts.data();
  desc.vertIndicesPerFace = idx.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Options opt(Sdc::SCHEME_LOOP, sdc);
  opt.validateFullTopology = true;
  return std::unique_ptr<Far::TopologyRefiner>(Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Create(desc, opt));
}

}  // namespace

bool subdiv_available() { return true; }

Result<SubdivResult> loop_subdivide(const Mesh& cage, int levels, Executor* executor) {
  if (levels < 0 || levels > 6) return make_error("subdiv: levels must be in [0, 6], got " + std::to_string(levels));
  if (cage.triangles.empty()) return make_error("subdiv: the cage has no triangles");
  // Compact: only referenced vertices.
  std::vector<int> remap(cage.positions.size(), -1);
  std::vector<P3> cv;
  std::vector<int> idx, counts(cage.triangles.size(), 3);
  idx.reserve(cage.triangles.size() * 3);
  for (std::size_t f = 0; f < cage.triangles.size(); ++f)
    for (auto v : cage.triangles[f]) {
      if (v >= cage.positions.size())
        return make_error("subdiv: triangle " + std::to_string(f) + ": vertex " + std::to_string(v) + " out of range");
      if (remap[v] < 0) {
        remap[v] = int(cv.size());
        cv.push_back({cage.positions[v].x, cage.positions[v].y, cage.positions[v].z});
      }
      idx.push_back(remap[v]);
    }
  auto uniform = make_refiner(int(cv.size()), counts, idx);
  auto adaptive = make_refiner(int(cv.size()), counts, idx);
  if (!uniform || !adaptive) return make_error("subdiv: OpenSubdiv rejected the cage (not manifold?)");
  Far::TopologyRefiner::UniformOptions uo(levels);
  uo.fullTopologyInLastLevel = true;
  if (levels > 0) uniform->RefineUniform(uo);
  // Patches isolated to level 4 (the refinement matches the patch options).
  Far::PatchTableFactory::Options popt(4);
  popt.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
  // Single-precision patch stencils: with SetPatchPrecision<double>() the
  // Gregory triangles' local points came out as garbage (OpenSubdiv 3.5.0,
  // ComputeLocalPointValues); the basis is evaluated in double either way
  // and limit_check stays below 1e-6 (lod_test).
  popt.generateVaryingTables = false;
  adaptive->RefineAdaptive(popt.GetRefineAdaptiveOptions());

  // Parametric location (base face, s, t) of every face corner, level by level.
  struct Corners {
    int base;
    double s[3], t[3];
  };
  std::vector<Corners> faces(std::size_t(uniform->GetLevel(0).GetNumFaces()));
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = {int(f), {0, 1, 0}, {0, 0, 1}};
  for (int l = 1; l <= levels; ++l) {
    const Far::TopologyLevel& parent = uniform->GetLevel(l - 1);
    const Far::TopologyLevel& child = uniform->GetLevel(l);
    // Child vertex -> parent vertex (>= 0) or parent edge (-1 - e).
    std::vector<int> origin(std::size_t(child.GetNumVertices()), 0);
    for (int v = 0; v < parent.GetNumVertices(); ++v) {
      const int c = parent.GetVertexChildVertex(v);
      if (c >= 0) origin[std::size_t(c)] = v;
    }
    for (int e = 0; e < parent.GetNumEdges(); ++e) {
      const int c = parent.GetEdgeChildVertex(e);
      if (c >= 0) origin[std::size_t(c)] = -1 - e;
    }
    std::vector<Corners> next(std::size_t(child.GetNumFaces()));
    for (int f = 0; f < child.GetNumFaces(); ++f) {
      const int pf = child.GetFaceParentFace(f);
      const Corners& pc = faces[std::size_t(pf)];
      const auto pv = parent.GetFaceVertices(pf);
      auto corner_of = [&](int v) {
        for (int k = 0; k < pv.size(); ++k)
          if (pv[k] == v) return k;
        return 0;
      };
      const auto fv = child.GetFaceVertices(f);
      Corners c{pc.base, {}, {}};
      for (int k = 0; k < 3; ++k) {
        const int o = origin[std::size_t(fv[k])];
        if (o >= 0) {
          const int i = corner_of(o);
          c.s[k] = pc.s[i], c.t[k] = pc.t[i];
        } else {
          const auto ev = parent.GetEdgeVertices(-1 - o);
          const int i = corner_of(ev[0]), j = corner_of(ev[1]);
          c.s[k] = (pc.s[i] + pc.s[j]) / 2, c.t[k] = (pc.t[i] + pc.t[j]) / 2;
        }
      }
      next[std::size_t(f)] = c;
    }
    faces = std::move(next);
  }
  const Far::TopologyLevel& last = uniform->GetLevel(levels);
  const std::size_t nv = std::size_t(last.GetNumVertices());
  std::vector<int> vbase(nv, -1);
  std::vector<double> vs(nv), vt(nv);
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto fv = last.GetFaceVertices(f);
    for (int k = 0; k < 3; ++k) {
      const std::size_t v = std::size_t(fv[k]);
      if (vbase[v] >= 0) continue;
      vbase[v] = faces[std::size_t(f)].base, vs[v] = faces[std::size_t(f)].s[k], vt[v] = faces[std::size_t(f)].t[k];
    }
  }
  // The limit surface at every refined vertex, from the adaptive refiner's
  // patches (Loop: one ptex face per base triangle): the refined and local
  // points once, then each location's patch basis — in parallel, and without
  // a stencil per location (a limit stencil table with second derivatives
  // for 933k locations took ~10 s and most of the subdivision's memory).
  std::unique_ptr<const Far::PatchTable> patches(Far::PatchTableFactory::Create(*adaptive, popt));
  if (!patches) return make_error("subdiv: OpenSubdiv could not build the limit patches");
  const int refined = adaptive->GetNumVerticesTotal();
  std::vector<P3> points(std::size_t(refined + patches->GetNumLocalPoints()));
  std::copy(cv.begin(), cv.end(), points.begin());
  {
    Far::PrimvarRefinerReal<double> pr(*adaptive);
    P3* src = points.data();
    for (int l = 1; l <= adaptive->GetMaxLevel(); ++l) {
      P3* dst = src + adaptive->GetLevel(l - 1).GetNumVertices();
      pr.Interpolate(l, src, dst);
      src = dst;
    }
    if (patches->GetNumLocalPoints() > 0) patches->ComputeLocalPointValues(points.data(), points.data() + refined);
  }
  const Far::PatchMap patch_map(*patches);
  std::vector<P3> pos(nv), du(nv), dv(nv), duu(nv), duv(nv), dvv(nv);
  std::vector<std::uint8_t> missing(nv, 0);
  parallel_for(executor, nv, [&](std::size_t v) {
    const Far::PatchTable::PatchHandle* h = vbase[v] < 0 ? nullptr : patch_map.FindPatch(vbase[v], vs[v], vt[v]);
    if (!h) {
      missing[v] = 1;
      return;
    }
    constexpr int kMax = 20;  // control points of the largest patch (Gregory)
    double w[6][kMax];
    patches->EvaluateBasis(*h, vs[v], vt[v], w[0], w[1], w[2], w[3], w[4], w[5]);
    const Far::ConstIndexArray cvs = patches->GetPatchVertices(*h);
    P3* out[6] = {&pos[v], &du[v], &dv[v], &duu[v], &duv[v], &dvv[v]};
    for (int k = 0; k < cvs.size() && k < kMax; ++k)
      for (int d = 0; d < 6; ++d) out[d]->AddWithWeight(points[std::size_t(cvs[k])], w[d][k]);
  });
  if (std::find(missing.begin(), missing.end(), 1) != missing.end())
    return make_error("subdiv: a refined vertex has no limit patch (vertex " +
                      std::to_string(std::find(missing.begin(), missing.end(), 1) - missing.begin()) + ")");

  SubdivResult out;
  out.mesh.positions.resize(nv);
  out.curvature.assign(nv, 0.0);
  for (std::size_t v = 0; v < nv; ++v) {
    const std::size_t i = v;
    out.mesh.positions[v] = {pos[i].x, pos[i].y, pos[i].z};
    const P3 n0 = cross(du[i], dv[i]);
    const double nn = std::sqrt(dot(n0, n0));
    const double E = dot(du[i], du[i]), F = dot(du[i], dv[i]), G = dot(dv[i], dv[i]);
    const double det = E * G - F * F;
    if (!(nn > 0) || !(det > 0)) continue;  // singular parameterization (rare): leave 0
    const P3 n{n0.x / nn, n0.y / nn, n0.z / nn};
    const double L = dot(duu[i], n), M = dot(duv[i], n), N = dot(dvv[i], n);
    const double K = (L * N - M * M) / det, H = (E * N - 2 * F * M + G * L) / (2 * det);
    out.curvature[v] = std::sqrt(std::max(0.0, 4 * H * H - 2 * K));
  }
  out.mesh.triangles.resize(std::size_t(last.GetNumFaces()));
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto fv = last.GetFaceVertices(f);
    out.mesh.triangles[std::size_t(f)] = {std::uint32_t(fv[0]), std::uint32_t(fv[1]), std::uint32_t(fv[2])};
  }
  // Self-check against PrimvarRefiner's limit positions of the last level.
  {
    std::vector<P3> src = cv, dst;
    Far::PrimvarRefinerReal<double> pr(*uniform);
    for (int l = 1; l <= levels; ++l) {
      dst.assign(std::size_t(uniform->GetLevel(l).GetNumVertices()), P3{});
      pr.Interpolate(l, src, dst);
      src.swap(dst);
    }
    std::vector<P3> lim(nv);
    pr.Limit(src, lim);
    double worst = 0;
    for (std::size_t v = 0; v < nv; ++v) {
      const P3 d = sub(lim[v], P3{out.mesh.positions[v].x, out.mesh.positions[v].y, out.mesh.positions[v].z});
      worst = std::max(worst, std::sqrt(dot(d, d)));
    }
    out.limit_check = worst;
  }
  out.keys = rank_keys(out.curvature);
  return out;
}
#endif

}  // namespace rtm
