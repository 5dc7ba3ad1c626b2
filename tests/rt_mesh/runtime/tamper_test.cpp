// Untrusted connectivity data (issue 17): an asset that is well formed but
// whose charts were altered after the bake — bits flipped in chart_uv and
// chart_weights (also flips that keep every chart a disk, issue 24), chart
// vertices shuffled, offsets truncated — is refused at
// load naming the element, or rebuilds into a valid surface, or makes the
// rebuilder fall back to the stored full-detail triangles. Never a broken
// surface, never a crash. On every shared asset (RTMESH_TAMPER_ASSETS, a
// comma-separated list, narrows it: the sanitizer stages).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <array>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/primitive.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/keys.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/verify.h"

namespace fs = std::filesystem;

namespace {

const std::vector<std::string>& assets() {
  static const std::vector<std::string> all{
      "bunny.obj",     "hand_lowres.obj", "blub_lowres.obj", "spot.obj",       "skull_lowres.obj",
      "armadillo.obj", "mountain.obj",    "plane_holes.obj", "hammer.obj",     "torusknot.gltf",
      "Fox.glb",       "MorphStressTest.gltf", "CesiumMilkTruck.glb", "AnisotropyBarnLamp/AnisotropyBarnLamp.gltf"};
  return all;
}

/// RTMESH_TAMPER_ASSETS (comma-separated) narrows the run; unset: all.
bool wanted(const std::string& name) {
  const char* e = std::getenv("RTMESH_TAMPER_ASSETS");
  if (!e) return true;
  std::stringstream ss(e);
  for (std::string s; std::getline(ss, s, ',');)
    if (s == name) return true;
  return false;
}

/// The shared asset baked as `rtmesh bake` does, written as .gltf and loaded back.
struct Baked {
  fs::path file;
  rtm::Asset asset;
  rtm::SourceScene scene;
  std::vector<rtm::BakedMesh> baked;
};

Baked bake(const std::string& name) {
  Baked out;
  auto scene = rtm::load_source(fs::path(RTMESH_DATA_DIR) / name);
  EXPECT_TRUE(scene.ok()) << scene.error().message;
  if (!scene) return out;
  std::vector<rtm::BakedMesh> baked;
  for (rtm::SourcePrimitive& p : scene->primitives) {
    auto b = rtm::bake_primitive(p, {});
    EXPECT_TRUE(b.ok()) << name << ": " << b.error().message;
    if (!b) return out;
    baked.push_back(std::move(b).value());
  }
  rtm::keep_shared_positions(scene->primitives, baked);
  const fs::path dir = fs::temp_directory_path() / "rtmesh_tamper_test";
  fs::create_directories(dir);
  out.file = dir / (fs::path(name).stem().string() + ".gltf");
  EXPECT_TRUE(rtm::write_asset(*scene, baked, out.file).ok());
  auto a = rtm::load_asset(out.file);
  EXPECT_TRUE(a.ok()) << a.error().message;
  if (a) out.asset = std::move(a).value();
  out.scene = std::move(scene).value();
  out.baked = std::move(baked);
  return out;
}

/// Outcome of one tampered primitive.
enum class Outcome { refused, valid, fallback, broken };

const char* name_of(Outcome o) {
  switch (o) {
    case Outcome::refused: return "refused";
    case Outcome::valid: return "valid";
    case Outcome::fallback: return "fallback";
    default: return "broken";
  }
}

/// Checks one rebuilt index list independently of the rebuilder: no
/// directed edge twice, and (welded by position) no open edge whose ends are
/// not both on the input's own open boundary.
bool surface_ok(const rtm::AssetPrimitive& p, std::span<const std::uint32_t> idx, const std::set<std::uint32_t>& open) {
  const auto& weld = p.source.weld;
  std::set<std::pair<std::uint32_t, std::uint32_t>> directed;
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = weld[idx[i + std::size_t(k)]], b = weld[idx[i + std::size_t((k + 1) % 3)]];
      if (a == b) {
        if (std::getenv("TAMPER_DEBUG")) std::printf("degenerate triangle at %zu\n", i / 3);
        return false;
      }
      if (!directed.insert({a, b}).second) {
        if (std::getenv("TAMPER_DEBUG")) {
          std::printf("directed edge (%u,%u) twice\n", a, b);
          for (std::size_t j = 0; j + 2 < idx.size(); j += 3)
            for (int q = 0; q < 3; ++q)
              if (weld[idx[j + std::size_t(q)]] == a && weld[idx[j + std::size_t((q + 1) % 3)]] == b) {
                std::printf("  tri (%u,%u,%u) in charts:", idx[j], idx[j + 1], idx[j + 2]);
                for (std::size_t c = 0; c < p.baked.charts.size(); ++c) {
                  const auto& vs = p.baked.charts[c].vertices;
                  int hits = 0;
                  for (int z = 0; z < 3; ++z) hits += std::find(vs.begin(), vs.end(), idx[j + std::size_t(z)]) != vs.end();
                  if (hits == 3) std::printf(" %zu", c);
                }
                std::printf("\n");
              }
          for (std::uint32_t w : {a, b}) {
            std::printf("  position %u on the boundary of charts:", w);
            for (std::size_t c = 0; c < p.baked.charts.size(); ++c)
              for (std::uint32_t k : p.baked.charts[c].boundary)
                if (weld[p.baked.charts[c].vertices[k]] == w) std::printf(" %zu(id %u)", c, p.baked.charts[c].vertices[k]);
            std::printf("\n");
          }
        }
        return false;
      }
    }
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a}) && !(open.count(a) && open.count(b))) {
      if (std::getenv("TAMPER_DEBUG")) std::printf("open edge (%u,%u) not on the input's boundary\n", a, b);
      return false;
    }
  return true;
}

/// Load checks, then rebuilds at several levels and one view: every result
/// must be a valid surface, or the fallback (exactly the stored triangles).
Outcome exercise(rtm::AssetPrimitive p, const std::string& where, bool many_selections = false) {
  if (rtm::Status s = rtm::check_baked(p.baked, p.source.mesh.positions.size(), p.source.mesh.triangles.size(), where);
      !s) {
    EXPECT_EQ(s.error().message.rfind(where + ": ", 0), 0u) << s.error().message;
    return Outcome::refused;
  }
  std::vector<rtm::Tri> welded;
  for (const rtm::Tri& t : p.source.mesh.triangles)
    welded.push_back({p.source.weld[t[0]], p.source.weld[t[1]], p.source.weld[t[2]]});
  const rtm::EdgeTable edges(welded);
  std::set<std::uint32_t> open;
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e)
    if (edges.face_count(e) == 1) open.insert(rtm::key_first(edges.key(e))), open.insert(rtm::key_second(edges.key(e)));
  const rtm::LodKeys keys = rtm::primitive_keys(p);
  rtm::PrimitiveRebuilder r(p, keys);
  std::vector<rtm::Selection> sels;
  for (float l : {1.0f, 0.6f, 0.3f, 0.1f}) sels.push_back({l});
  rtm::Selection view;
  view.pixel_error = 2.0f;
  view.eye = p.source.mesh.positions[0];
  view.eye.z += 3.0;
  sels.push_back(view);
  if (many_selections) {  // every level a tenth apart and views from three sides, near and far
    for (float l : {0.9f, 0.8f, 0.7f, 0.5f, 0.4f, 0.2f, 0.05f, 0.0f}) sels.push_back({l});
    for (int k = 0; k < 3; ++k) {
      rtm::Selection v = view;
      v.eye = p.source.mesh.positions[(k + 1) * p.source.mesh.positions.size() / 4];
      (k == 0 ? v.eye.x : k == 1 ? v.eye.y : v.eye.z) += k == 2 ? 10.0 : 0.5;
      v.pixel_error = k == 2 ? 0.5f : 4.0f;
      sels.push_back(v);
    }
  }
  std::vector<std::uint32_t> idx(r.index_capacity());
  bool fell_back = false;
  for (const rtm::Selection& s : sels) {
    r.rebuild(s);
    if (r.index_count() > r.index_capacity()) return Outcome::broken;
    idx.resize(r.index_capacity());
    idx.resize(r.write_indices(idx));
    if (!r.fallback().empty()) {
      if (std::getenv("TAMPER_DEBUG")) std::printf("fallback at level %g px %g: %s\n", s.level, s.pixel_error, r.fallback().c_str());
      fell_back = true;
      // Exactly the stored triangles (as a set, with their winding).
      std::multiset<std::array<std::uint32_t, 3>> got, want;
      auto canon = [](std::array<std::uint32_t, 3> t) {
        std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
        return t;
      };
      for (std::size_t i = 0; i + 2 < idx.size(); i += 3) got.insert(canon({idx[i], idx[i + 1], idx[i + 2]}));
      for (const rtm::Tri& t : p.source.mesh.triangles) want.insert(canon({t[0], t[1], t[2]}));
      if (got != want) return Outcome::broken;
    } else if (!surface_ok(p, idx, open)) {
      if (std::getenv("TAMPER_DEBUG")) std::printf("  at level %g pixel_error %g\n", s.level, s.pixel_error);
      return Outcome::broken;
    }
  }
  return fell_back ? Outcome::fallback : Outcome::valid;
}

class TamperTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TamperTest, RefusedValidOrFallbackNeverBroken) {
  if (!wanted(GetParam())) GTEST_SKIP() << "not in RTMESH_TAMPER_ASSETS";
  const Baked b = bake(GetParam());
  ASSERT_FALSE(b.asset.primitives.empty());
  std::map<std::string, std::map<std::string, int>> table;  // tamper -> outcome -> count
  std::mt19937 rng(1234);
  for (std::size_t pi = 0; pi < b.asset.primitives.size(); ++pi) {
    const rtm::AssetPrimitive& clean = b.asset.primitives[pi];
    const std::string where = clean.source.name;
    // Untampered: valid at every level and view (no false alarm).
    EXPECT_EQ(exercise(clean, where), Outcome::valid) << where << ": the untampered asset must rebuild normally";
    const std::size_t K = clean.baked.charts.size();
    for (int trial = 0; trial < 6; ++trial) {
      for (const char* kind : {"uv bits", "weight bits", "shuffled vertices", "swapped interior"}) {
        rtm::AssetPrimitive p = clean;
        const std::size_t c = std::uniform_int_distribution<std::size_t>(0, K - 1)(rng);
        rtm::BakedChart& ch = p.baked.charts[c];
        const std::string k = kind;
        if (k == "uv bits" || k == "weight bits") {
          std::vector<float>& v = k == "uv bits" ? ch.uv : ch.weights;
          for (int f = 0; f < 4; ++f) {
            const std::size_t i = std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng);
            std::uint32_t bits;
            std::memcpy(&bits, &v[i], 4);
            bits ^= 1u << std::uniform_int_distribution<int>(0, 31)(rng);
            std::memcpy(&v[i], &bits, 4);
          }
        } else if (k == "shuffled vertices") {
          std::shuffle(ch.vertices.begin(), ch.vertices.end(), rng);
        } else {
          // Two interior vertices trade places: structure intact, geometry wrong.
          std::vector<std::size_t> interior;
          std::vector<std::uint8_t> bnd(ch.vertices.size(), 0);
          for (std::uint32_t x : ch.boundary) bnd[x] = 1;
          for (std::size_t i = 0; i < ch.vertices.size(); ++i)
            if (!bnd[i]) interior.push_back(i);
          if (interior.size() < 2) continue;
          std::shuffle(interior.begin(), interior.end(), rng);
          std::swap(ch.vertices[interior[0]], ch.vertices[interior[1]]);
          // Only the full check sees it (RtMeshInstanceCreateInfo::verify, rtmesh render --verify).
          EXPECT_FALSE(rtm::verify_charts(p.baked.charts, p.source.mesh.triangles, p.source.weld).exact())
              << where << ": swapped interior vertices of chart " << c << " pass verify_charts";
        }
        const Outcome o = exercise(p, where);
        ++table[kind][name_of(o)];
        EXPECT_NE(o, Outcome::broken) << where << ": " << kind << " in chart " << c << " gave a broken surface";
      }
    }
    // Weight bits that keep every chart a disk (issue 24.4): each tampered
    // chart's own regular triangulation still holds every point and closes
    // on its stored boundary loop, so a per-chart disk check passes; the
    // surface must stay closed at every level and view, or fall back.
    for (int trial = 0; trial < 2; ++trial) {
      for (int attempt = 0; attempt < 40; ++attempt) {
        rtm::AssetPrimitive p = clean;
        const std::size_t c = std::uniform_int_distribution<std::size_t>(0, K - 1)(rng);
        rtm::BakedChart& ch = p.baked.charts[c];
        for (int f = 0; f < 6; ++f) {
          const std::size_t i = std::uniform_int_distribution<std::size_t>(0, ch.weights.size() - 1)(rng);
          std::uint32_t bits;
          std::memcpy(&bits, &ch.weights[i], 4);
          bits ^= 1u << std::uniform_int_distribution<int>(0, 30)(rng);  // any bit but the sign
          std::memcpy(&ch.weights[i], &bits, 4);
        }
        if (!std::all_of(ch.weights.begin(), ch.weights.end(), [](float w) { return std::isfinite(w); })) continue;
        const rtm::RegularTriangulation rt = rtm::regular_triangulation(ch.uv, ch.weights);
        if (rt.hidden != 0 || rt.triangles.size() + 2 != 2 * ch.vertices.size() - ch.boundary.size()) continue;
        const Outcome o = exercise(p, where, /*many_selections=*/true);
        ++table["weight bits, every chart a disk"][name_of(o)];
        EXPECT_NE(o, Outcome::broken) << where << ": weight bits keeping chart " << c << " a disk gave a broken surface";
        break;
      }
    }
  }
  // Truncated offsets, through the file: refused at load, naming the accessor.
  {
    std::ifstream in(b.file);
    nlohmann::json doc = nlohmann::json::parse(in);
    auto& rt = doc["meshes"][0]["primitives"][0]["extras"]["rtmesh"];
    const int acc = rt["chart_vertex_offsets"].get<int>();
    doc["accessors"][std::size_t(acc)]["count"] = doc["accessors"][std::size_t(acc)]["count"].get<int>() - 1;
    const fs::path cut = b.file.parent_path() / (b.file.stem().string() + "_cut.gltf");
    std::ofstream(cut) << doc.dump();
    auto a = rtm::load_asset(cut);
    ASSERT_FALSE(a.ok()) << "truncated offsets loaded";
    EXPECT_NE(a.error().message.find("chart_vertex_offsets"), std::string::npos) << a.error().message;
    ++table["truncated offsets"]["refused"];
    fs::remove(cut);
  }
  std::ostringstream summary;
  for (const auto& [kind, outcomes] : table) {
    summary << "  " << kind << ":";
    for (const auto& [o, n] : outcomes) summary << " " << o << " " << n;
    summary << "\n";
  }
  std::printf("%s\n%s", GetParam().c_str(), summary.str().c_str());
  fs::remove(b.file);
}

// The same through the CLI (`rtmesh lod`, what a pipeline tool runs): weight
// bit flips that keep every chart a disk, written into the asset file; at
// every level the OBJ written has no open edge the input lacks and no
// doubled edge (welded by position), or the command says it fell back and
// wrote the stored triangles.
TEST(TamperCli, LodOfAlteredWeightsIsClosedOrFallsBack) {
  const fs::path rtmesh = fs::path(RTMESH_BIN_DIR) / "rtmesh";
  if (!fs::exists(rtmesh)) GTEST_SKIP() << "no " << rtmesh;
  std::mt19937 rng(77);
  std::map<std::string, int> outcome;
  // hand_lowres and plane_holes: where the CLI of 2590b2f wrote open meshes
  // for 6 and 23 of 30 such cases (it ignored the rebuild's checks).
  for (const std::string name : {"spot.obj", "hand_lowres.obj", "plane_holes.obj", "armadillo.obj"}) {
    if (!wanted(name)) continue;
    Baked b = bake(name);
    ASSERT_FALSE(b.baked.empty());
    const rtm::SourcePrimitive& src = b.scene.primitives.front();
    // Welded by position (seam sides are one vertex): the closed input must stay closed.
    auto weld_of = [](const rtm::Mesh& m) {
      std::vector<std::uint32_t> weld(m.positions.size());
      std::map<std::array<double, 3>, std::uint32_t> at;
      for (std::uint32_t v = 0; v < weld.size(); ++v)
        weld[v] = at.emplace(std::array<double, 3>{m.positions[v].x, m.positions[v].y, m.positions[v].z}, v).first->second;
      return weld;
    };
    int cases = 0;
    for (int attempt = 0; attempt < 200 && cases < 6; ++attempt) {
      std::vector<rtm::BakedMesh> baked = b.baked;
      rtm::BakedMesh& bm = baked.front();
      const std::size_t c = std::uniform_int_distribution<std::size_t>(0, bm.charts.size() - 1)(rng);
      rtm::BakedChart& ch = bm.charts[c];
      for (int f = 0; f < 6; ++f) {
        const std::size_t i = std::uniform_int_distribution<std::size_t>(0, ch.weights.size() - 1)(rng);
        std::uint32_t bits;
        std::memcpy(&bits, &ch.weights[i], 4);
        bits ^= 1u << std::uniform_int_distribution<int>(0, 30)(rng);
        std::memcpy(&ch.weights[i], &bits, 4);
      }
      if (!std::all_of(ch.weights.begin(), ch.weights.end(), [](float w) { return std::isfinite(w); })) continue;
      const rtm::RegularTriangulation rt = rtm::regular_triangulation(ch.uv, ch.weights);
      if (rt.hidden != 0 || rt.triangles.size() + 2 != 2 * ch.vertices.size() - ch.boundary.size()) continue;
      ++cases;
      const fs::path dir = b.file.parent_path();
      const fs::path asset = dir / (fs::path(name).stem().string() + "_w.gltf");
      ASSERT_TRUE(rtm::write_asset(b.scene, baked, asset).ok());
      for (const char* level : {"1", "0.4", "0.1"}) {
        const fs::path obj = dir / "tampered.obj", err = dir / "tampered.err";
        const std::string cmd = "'" + rtmesh.string() + "' lod '" + asset.string() + "' --level " + level + " -o '" +
                                obj.string() + "' --force 2>'" + err.string() + "' >/dev/null";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        std::ifstream e(err);
        const std::string said((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
        auto mesh = rtm::load_obj(obj);
        ASSERT_TRUE(mesh.ok()) << mesh.error().message;
        // The OBJ keeps the asset's vertex order: weld and rim by the input's ids
        // (its text coordinates are rounded).
        ASSERT_EQ(mesh->positions.size(), src.mesh.positions.size());
        const std::vector<std::uint32_t> weld = weld_of(src.mesh);
        std::set<std::pair<std::uint32_t, std::uint32_t>> directed;
        bool ok = true;
        for (const rtm::Tri& t : mesh->triangles)
          for (int k = 0; k < 3; ++k)
            ok = directed.insert({weld[t[std::size_t(k)]], weld[t[std::size_t((k + 1) % 3)]]}).second && ok;
        // Open only where the input is (both ends on its boundary).
        std::set<std::uint32_t> rim;
        {
          std::set<std::pair<std::uint32_t, std::uint32_t>> in;
          for (const rtm::Tri& t : src.mesh.triangles)
            for (int k = 0; k < 3; ++k) in.insert({weld[t[std::size_t(k)]], weld[t[std::size_t((k + 1) % 3)]]});
          for (const auto& [x, y] : in)
            if (!in.count({y, x})) rim.insert(x), rim.insert(y);
        }
        for (const auto& [x, y] : directed) ok = ok && (directed.count({y, x}) || (rim.count(x) && rim.count(y)));
        const bool fell_back = said.find("failed a check") != std::string::npos;
        EXPECT_TRUE(ok) << name << " chart " << c << " at level " << level << ": an open or doubled edge"
                        << (fell_back ? " (after a fallback)" : "");
        ++outcome[fell_back ? "fallback" : "closed"];
        if (fell_back)  // the stored triangles: as many as the input
          EXPECT_EQ(mesh->triangles.size(), src.mesh.triangles.size()) << said;
      }
      fs::remove(asset);
    }
    EXPECT_EQ(cases, 6) << name << ": found fewer disk-keeping weight flips than asked";
  }
  std::printf("rtmesh lod on altered weights (every chart a disk):");
  for (const auto& [k, n] : outcome) std::printf(" %s %d", k.c_str(), n);
  std::printf("\n");
}

INSTANTIATE_TEST_SUITE_P(SharedAssets, TamperTest, ::testing::ValuesIn(assets()), [](const auto& info) {
  std::string s = fs::path(info.param).stem().string();
  std::replace_if(s.begin(), s.end(), [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); }, '_');
  return s;
});

}  // namespace
