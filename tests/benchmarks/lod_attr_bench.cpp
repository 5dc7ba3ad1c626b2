// lod_attr_bench: the texture-space and normal error of LOD (issue 26,
// attributes) — RT levels against meshoptimizer at equal triangle counts on
// textured glTF assets.
//
// Per primitive with TEXCOORD_0 or NORMAL and per vertex fraction (default
// 10 and 25 % of the welded positions), five simplifications of the same
// attribute vertices:
//   rt-geom   the greedy removal order priced by positions only (uv and normal weights 0)
//   rt-attr   the greedy priced with uv and normals (the bake's default weights, or --uv-weight/--normal-weight)
//   mo18      Debian's meshopt_simplify 0.18 (positions; seams kept from the index data)
//   mo13      meshoptimizer 1.3.0 meshopt_simplify             (with --meshopt-js DIR)
//   mo13-attr meshoptimizer 1.3.0 meshopt_simplifyWithAttributes, uv and
//             normals with the same weights as rt-attr          (with --meshopt-js DIR)
// each at the triangle count of rt-attr's level, target_error 1, no flags.
// Measured against the input (rtm::cgal::attribute_error, 50k samples by
// area): uv difference (% of the texture width; mean, 95th percentile),
// normal angle (degrees; mean, p95), and the symmetric Hausdorff distance (%
// of the diagonal). A summary gives rt-attr / the best meshopt per measure.
//
// usage: lod_attr_bench [--meshopt-js DIR] [--uv-weight W] [--normal-weight W] [--fractions 0.1,0.25] [FILE...]
//   FILE: a .gltf/.glb path or a file name in the test data folder; default
//   CesiumMilkTruck.glb and Fox.glb.
#include <meshoptimizer.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench_mesh.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/cgal/mesh_metrics.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/kept.h"
#include "rt_mesh/runtime/rebuilder.h"

namespace {

using rtm::Tri;
using rtm::Vec3;

std::string g_js;  // install.sh's DIR; empty: 0.18 only
double g_uv_weight = -1, g_normal_weight = -1;  // < 0: the bake's defaults

struct Method {
  std::string name;
  std::vector<Tri> tris;
};

/// The RT level of a bake that keeps `target` welded positions, in the
/// primitive's attribute vertices.
std::vector<Tri> rt_level(const rtm::BakedMesh& baked, const std::vector<std::uint32_t>& weld, std::size_t target) {
  const float level = rtm::level_for_position_count(baked, baked.lod_greedy, weld, target);
  rtm::ChartRebuilder r(baked);
  return r.rebuild(rtm::kept_vertices(baked, baked.lod_greedy, level));
}

/// meshoptimizer 1.3.0 (simplify_attributes.mjs under node) for each
/// (target triangles, with attributes) request, on the referenced vertices.
std::vector<std::vector<Tri>> simplify_js(const std::vector<float>& pos, const std::vector<float>& attr, std::uint32_t stride,
                                          const std::vector<float>& weights, const std::vector<unsigned>& idx,
                                          const std::vector<std::pair<std::size_t, bool>>& requests) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("lod_attr_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path in = dir / "in.bin", out = dir / "out.bin";
  std::FILE* f = std::fopen(in.c_str(), "wb");
  if (!f) std::fprintf(stderr, "lod_attr_bench: cannot write %s\n", in.c_str()), std::exit(1);
  const std::uint32_t head[4] = {std::uint32_t(pos.size() / 3), std::uint32_t(idx.size()), std::uint32_t(requests.size()), stride};
  std::fwrite(head, 4, 4, f);
  std::fwrite(pos.data(), 4, pos.size(), f);
  std::fwrite(attr.data(), 4, attr.size(), f);
  std::fwrite(weights.data(), 4, weights.size(), f);
  std::fwrite(idx.data(), 4, idx.size(), f);
  for (const auto& [t, with] : requests) {
    const std::uint32_t r[2] = {std::uint32_t(3 * t), with ? 1u : 0u};
    std::fwrite(r, 4, 2, f);
  }
  std::fclose(f);
  const std::string cmd = "node '" + std::string(RTMESH_MESHOPT_JS_ATTR) + "' '" + g_js + "' '" + in.string() + "' '" +
                          out.string() + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "lod_attr_bench: meshoptimizer 1.3.0 failed (%s); install it with tests/benchmarks/meshopt_js/install.sh %s\n",
                 cmd.c_str(), g_js.c_str());
    std::exit(1);
  }
  std::vector<std::vector<Tri>> result;
  f = std::fopen(out.c_str(), "rb");
  for (std::size_t r = 0; f && r < requests.size(); ++r) {
    std::uint32_t n = 0;
    if (std::fread(&n, 4, 1, f) != 1) break;
    std::vector<std::uint32_t> v(n);
    if (std::fread(v.data(), 4, n, f) != n) break;
    auto& t = result.emplace_back();
    for (std::size_t i = 0; i + 2 < n; i += 3) t.push_back({v[i], v[i + 1], v[i + 2]});
  }
  if (f) std::fclose(f);
  std::filesystem::remove_all(dir);
  if (result.size() != requests.size()) std::fprintf(stderr, "lod_attr_bench: short output from %s\n", cmd.c_str()), std::exit(1);
  return result;
}

struct Worst {
  double uv_mean = 0, uv_p95 = 0, n_mean = 0, n_p95 = 0, haus = 0;
};

void run(const std::string& arg, const std::vector<double>& fractions, std::map<double, Worst>& worst) {
  std::filesystem::path path = arg;
  if (!std::filesystem::exists(path)) path = std::filesystem::path(RTMESH_DATA_DIR) / arg;
  auto scene = rtm::load_source(path);
  if (!scene) std::fprintf(stderr, "lod_attr_bench: %s\n", scene.error().message.c_str()), std::exit(1);
  for (const rtm::SourcePrimitive& input : scene->primitives) {
    const std::size_t n = input.mesh.positions.size();
    const bool uv = input.texcoords.size() == 2 * n, normals = input.normals.size() == 3 * n;
    if ((!uv && !normals) || input.mesh.triangles.size() < 100) continue;
    rtm::PrimitiveBakeOptions geom, attr;
    geom.uv_weight = geom.normal_weight = 0;
    if (g_uv_weight >= 0) attr.uv_weight = g_uv_weight;
    if (g_normal_weight >= 0) attr.normal_weight = g_normal_weight;
    rtm::SourcePrimitive pg = input, pa = input;
    rtm::PrimitiveBakeReport report;
    auto bg = rtm::bake_primitive(pg, geom), ba = rtm::bake_primitive(pa, attr, &report);
    if (!bg || !ba) {
      std::fprintf(stderr, "lod_attr_bench: %s %s: %s (skipped)\n", path.filename().c_str(), input.name.c_str(),
                   (!bg ? bg.error() : ba.error()).message.c_str());
      continue;
    }
    if (pg.mesh.positions.size() != n || pa.mesh.positions.size() != n) {
      std::fprintf(stderr, "lod_attr_bench: %s: the bake changed the vertices (skipped)\n", input.name.c_str());
      continue;
    }
    std::size_t welded = 0;
    {
      const rtm::Mesh w = rtm::welded_mesh(input);
      for (std::uint8_t u : rtm::used_vertices(w)) welded += u;
    }
    std::printf("# %s %s: %zu triangles, %zu welded positions%s%s; %zu charts, %zu corners (attribute vertices), "
                "%zu welded positions the greedy never removes\n",
                path.filename().c_str(), input.name.c_str(), input.mesh.triangles.size(), welded, uv ? ", uv" : "",
                normals ? ", normals" : "", ba->charts.size(), ba->corners.size(), report.greedy_kept);
    Vec3 lo = input.mesh.positions[0], hi = lo;
    for (const Vec3& x : input.mesh.positions) {
      lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
      hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    const double diagonal = rtm::distance(lo, hi), extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    (void)extent;
    // meshopt's input: the referenced attribute vertices, welded where
    // position and every attribute agree (what the bake's charts use; an
    // unindexed asset such as the Fox would otherwise be all seams), compacted.
    const std::vector<std::uint32_t> aw = rtm::attribute_weld(input);
    std::vector<Tri> welded_input = input.mesh.triangles;
    for (Tri& t : welded_input)
      for (std::uint32_t& v : t) v = aw.size() == n ? aw[v] : v;
    std::vector<std::uint32_t> compact(n, UINT32_MAX), original;
    std::vector<float> pos, att;
    std::vector<unsigned> idx;
    const std::uint32_t stride = (uv ? 2 : 0) + (normals ? 3 : 0);
    for (const Tri& t : welded_input)
      for (std::uint32_t v : t) {
        if (compact[v] == UINT32_MAX) {
          compact[v] = std::uint32_t(original.size());
          original.push_back(v);
          pos.insert(pos.end(), {float(input.mesh.positions[v].x), float(input.mesh.positions[v].y), float(input.mesh.positions[v].z)});
          if (uv) att.insert(att.end(), {input.texcoords[2 * v], input.texcoords[2 * v + 1]});
          if (normals) att.insert(att.end(), {input.normals[3 * v], input.normals[3 * v + 1], input.normals[3 * v + 2]});
        }
        idx.push_back(compact[v]);
      }
    std::vector<float> weights;
    for (std::uint32_t k = 0; k < stride; ++k)
      weights.push_back(float(uv && k < 2 ? attr.uv_weight : attr.normal_weight));
    auto back = [&](const std::vector<unsigned>& r, std::size_t count) {
      std::vector<Tri> t;
      for (std::size_t i = 0; i + 2 < count; i += 3) t.push_back({original[r[i]], original[r[i + 1]], original[r[i + 2]]});
      return t;
    };
    std::vector<std::vector<Method>> rows;
    std::vector<std::pair<std::size_t, bool>> requests;
    for (double f : fractions) {
      const std::size_t target = std::size_t(std::llround(f * double(welded)));
      auto& m = rows.emplace_back();
      m.push_back({"rt-geom", rt_level(*bg, pg.weld, target)});
      m.push_back({"rt-attr", rt_level(*ba, pa.weld, target)});
      const std::size_t tris = m[1].tris.size();
      std::vector<unsigned> out(idx.size());
      const std::size_t k = meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), original.size(), 12, 3 * tris, 1.0f, 0, nullptr);
      m.push_back({"mo18", back(out, k)});
      requests.push_back({tris, false});
      requests.push_back({tris, true});
    }
    if (!g_js.empty()) {
      const auto js = simplify_js(pos, att, stride, weights, idx, requests);
      for (std::size_t r = 0; r < rows.size(); ++r) {
        auto to_ids = [&](const std::vector<Tri>& t) {
          std::vector<Tri> o;
          for (const Tri& x : t) o.push_back({original[x[0]], original[x[1]], original[x[2]]});
          return o;
        };
        rows[r].push_back({"mo13", to_ids(js[2 * r])});
        rows[r].push_back({"mo13-attr", to_ids(js[2 * r + 1])});
      }
    }
    const std::vector<float> no;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      std::map<std::string, rtm::cgal::AttributeError> e;
      std::map<std::string, double> h;
      for (const Method& m : rows[r]) {
        e[m.name] = rtm::cgal::attribute_error(input.mesh.positions, welded_input, m.tris, uv ? input.texcoords : no,
                                               normals ? input.normals : no);
        h[m.name] = rtm::cgal::surface_distance(input.mesh.positions, welded_input, m.tris, 1e-4 * diagonal).hausdorff;
        std::printf("%-22.22s %-28.28s %5.2f %-9s %6zu %8.3f %8.3f %8.3f %7.2f %7.2f\n", path.filename().c_str(),
                    input.name.c_str(), fractions[r], m.name.c_str(), m.tris.size(), 100 * h[m.name] / diagonal,
                    100 * e[m.name].uv_mean, 100 * e[m.name].uv_p95, e[m.name].normal_mean, e[m.name].normal_p95);
      }
      // rt-attr against the best meshopt result per measure, among those
      // that reached the triangle count (within 5 %; a simplifier that
      // stopped early is not at equal triangles).
      const double rt_tris = double(rows[r][1].tris.size());
      auto best = [&](auto get) {
        double b = 1e300;
        for (const Method& m : rows[r])
          if (m.name.rfind("mo", 0) == 0 && double(m.tris.size()) <= 1.05 * rt_tris) b = std::min(b, get(m.name));
        return b < 1e300 && b > 0 ? get("rt-attr") / b : 0.0;  // 0: no comparable meshopt result
      };
      Worst& w = worst[fractions[r]];
      if (uv) {
        w.uv_mean = std::max(w.uv_mean, best([&](const std::string& k) { return e[k].uv_mean; }));
        w.uv_p95 = std::max(w.uv_p95, best([&](const std::string& k) { return e[k].uv_p95; }));
      }
      if (normals) {
        w.n_mean = std::max(w.n_mean, best([&](const std::string& k) { return e[k].normal_mean; }));
        w.n_p95 = std::max(w.n_p95, best([&](const std::string& k) { return e[k].normal_p95; }));
      }
      w.haus = std::max(w.haus, best([&](const std::string& k) { return h[k]; }));
      std::fflush(stdout);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> fractions = {0.1, 0.25};
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--meshopt-js") == 0 && i + 1 < argc) g_js = std::filesystem::absolute(argv[++i]).string();
    else if (std::strcmp(argv[i], "--uv-weight") == 0 && i + 1 < argc) g_uv_weight = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--normal-weight") == 0 && i + 1 < argc) g_normal_weight = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--fractions") == 0 && i + 1 < argc) fractions = bench::parse_list(argv[++i]);
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: lod_attr_bench [--meshopt-js DIR] [--uv-weight W] [--normal-weight W] [--fractions 0.1,0.25] [FILE...]\n");
      return 2;
    } else files.push_back(argv[i]);
  }
  if (files.empty()) files = {"CesiumMilkTruck.glb", "Fox.glb", "AnisotropyBarnLamp/AnisotropyBarnLamp.gltf"};
  std::printf("%-22s %-28s %5s %-9s %6s %8s %8s %8s %7s %7s\n", "file", "primitive", "frac", "method", "tris", "haus%",
              "uv_mean%", "uv_p95%", "n_mean", "n_p95");
  std::map<double, Worst> worst;
  for (const std::string& f : files) run(f, fractions, worst);
  std::printf("\nworst rt-attr / best meshopt over the primitives (uv mean, uv p95, normal mean, normal p95, Hausdorff):\n");
  for (const auto& [f, w] : worst)
    std::printf("  %5.2f  %6.2fx %6.2fx %6.2fx %6.2fx %6.2fx\n", f, w.uv_mean, w.uv_p95, w.n_mean, w.n_p95, w.haus);
  return 0;
}
