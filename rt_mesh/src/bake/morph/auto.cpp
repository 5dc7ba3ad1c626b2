// Morphs without hand-made pairs (bake/morph_bake.h morph_bake_auto): the
// pose, then attempts with feature pairs and spread pairs (morph/align.cpp
// chooses them), each destination point optionally placed by the pose
// (MorphOptions::pose_pairs); by default both correspondences, plain and
// guided, and the one whose middle crumples less.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>

#include "internal.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/core/self_intersection.h"
#include "rt_mesh/core/topology.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace rtm {
namespace morph_detail {

std::vector<MorphPair> posed_pairs(const Mesh& destination, std::vector<MorphPair> pairs, const Similarity& pose) {
  // Two source points never share a destination point (a coarse
  // destination: the layout refuses two pairs on one vertex, and the bake
  // finds a pair's vertex by its position, so a copy at the same position
  // counts as taken too): the nearest point not taken.
  const Similarity to_dst = pose.inverse();
  std::vector<Vec3> taken;
  auto is_taken = [&](Vec3 y) {
    return std::any_of(taken.begin(), taken.end(), [&](Vec3 t) { return t.x == y.x && t.y == y.y && t.z == y.z; });
  };
  for (MorphPair& p : pairs) {
    const Vec3 q = to_dst.apply(p.source);
    std::uint32_t best = kNone;
    double bd = std::numeric_limits<double>::infinity();
    for (std::uint32_t v = 0; v < destination.positions.size(); ++v) {
      const double d = distance(destination.positions[v], q);
      if (d < bd && !is_taken(destination.positions[v])) bd = d, best = v;
    }
    if (best == kNone) continue;
    taken.push_back(destination.positions[best]);
    p.destination = destination.positions[best];
  }
  return pairs;
}

}  // namespace morph_detail

using namespace morph_detail;

namespace {

/// The attempts of morph_bake_auto under one set of options (genus 0 or
/// open): the feature pairs, then spread pairs under up to `max_attempts`
/// rotations, each spread attempt only while `may_try(attempts so far)`
/// (empty: always).
Result<MorphMesh> attempt_bakes(const Mesh& source, const Mesh& destination, std::size_t count,
                                const MorphOptions& options, MorphBakeReport* report, AutoPairsReport& out,
                                std::uint32_t max_attempts, const std::function<bool(std::uint32_t)>& may_try,
                                const std::function<void(std::uint32_t, const std::string&)>& on_failed_attempt) {
  std::string first_error = "no attempt";
  // Matched tips first (a limb's end on one mesh onto a limb's end on the
  // other); the spreads when that does not bake.
  std::size_t matched = 0;
  if (auto fp = feature_pairs(source, destination, count, out.pose, &matched); matched >= 2 && max_attempts > 0) {
    out.pairs = options.pose_pairs ? posed_pairs(destination, std::move(fp), out.pose) : fp;
    ++out.attempts;
    auto m = morph_bake_posed(source, destination, out.pairs, options, report, &out.pose);
    if (m) {
      out.feature_points = matched;
      return m;
    }
    first_error = m.error().message;
    if (on_failed_attempt) on_failed_attempt(out.attempts - 1, "feature points: " + m.error().message);
  }
  for (std::uint32_t a = 0; a < max_attempts && (!may_try || may_try(out.attempts)); ++a) {
    // Every four failed attempts two more pairs (up to 12): smaller charts,
    // shorter curves.
    const std::size_t k = std::min<std::size_t>(12, count + 2 * (a / 4));
    out.pairs = spread_pairs(source, destination, k, a, out.pose);
    if (options.pose_pairs) out.pairs = posed_pairs(destination, std::move(out.pairs), out.pose);
    ++out.attempts;
    auto m = morph_bake_posed(source, destination, out.pairs, options, report, &out.pose);
    if (m) return m;
    if (out.attempts == 1) first_error = m.error().message;
    if (on_failed_attempt) on_failed_attempt(out.attempts - 1, m.error().message);
  }
  return make_error("no spread of " + str(count) + " pairs in " + str(max_attempts) +
                    " rotations bakes (first: " + first_error + ")");
}

}  // namespace

double morph_crumpling(const MorphMesh& morph) {
  double worst = 0;
  for (const double t : {0.25, 0.5, 0.75}) {
    const std::vector<Tri> tris = morph_triangles(morph, t);
    const std::vector<Vec3> p = morph_positions(morph, t);
    if (!tris.empty()) worst = std::max(worst, double(self_intersecting_faces(p, tris)) / double(tris.size()));
  }
  return worst;
}

Result<MorphMesh> morph_bake_auto(const Mesh& source, const Mesh& destination, std::size_t count,
                                  const MorphOptions& options, MorphBakeReport* report, AutoPairsReport* used,
                                  std::uint32_t max_attempts,
                                  const std::function<void(std::uint32_t, const std::string&)>& on_failed_attempt) {
  if (count < 4 || count > 12) return make_error("morph: 4 to 12 automatic pairs");
  if (auto s = check_morph_pair(source, destination); !s) return s.error();
  AutoPairsReport local;
  AutoPairsReport& out = used ? (*used = {}) : local;
  out.pose = align_pose(source, destination);
  const EdgeTable edges(source.triangles);
  if (euler_characteristic(source.triangles, edges) < 2 && boundary_loops(source.triangles, edges).empty()) {
    // A handle: the layout comes from the handle loops, one try.
    out.attempts = 1;
    return morph_bake_posed(source, destination, {}, options, report, &out.pose);
  }
  const bool choose = options.choose_correspondence && !options.guide_curves && !options.pose_pairs;
  if (!choose)
    return attempt_bakes(source, destination, count, options, report, out, max_attempts, {}, on_failed_attempt);
  // The plain correspondence, then the guided one (guided curves + pose
  // pairs) with no more attempts than the plain one needed, and none when the
  // plain one is within issue 25's goal (0.5 % of the faces); the one that
  // crumples less on the straight blend is kept, and its path baked. (Scored
  // with their paths, the two came closer and the choice kept the worse
  // correspondence more often: ground truth 7.5 -> 8.5 % mean error.)
  MorphOptions straight = options;
  straight.path_keys = 0;
  auto with_path = [&](Result<MorphMesh> m) -> Result<MorphMesh> {
    if (m)
      if (Status st = bake_morph_path(*m, options.path_keys, options.executor); !st) return st.error();
    return m;
  };
  MorphOptions guided = straight;
  guided.guide_curves = guided.pose_pairs = true;
  AutoPairsReport g;
  g.pose = out.pose;
  MorphBakeReport guided_report;
  auto told = [&](std::uint32_t a, const std::string& why) {
    if (on_failed_attempt) on_failed_attempt(a, "guided correspondence: " + why);
  };
  Result<MorphMesh> plain = make_error("not baked"), other = make_error("not baked");
  constexpr double kGoal = 0.005;
  auto bake_plain = [&] {
    plain = attempt_bakes(source, destination, count, straight, report, out, max_attempts, {}, on_failed_attempt);
    out.crumpling_plain = plain ? morph_crumpling(*plain) : -1;
  };
  if (options.executor && options.executor->concurrency() > 1) {
    // Both at once. The guided attempts stop once the plain one is done and
    // they reached its count; a guided morph from beyond that count is
    // dropped, so the result is the one the serial order gives.
    std::atomic<bool> plain_done{false}, skip{false};
    std::atomic<std::uint32_t> budget{UINT32_MAX};
    parallel_for(
        options.executor, 2,
        [&](std::size_t i) {
          if (i == 0) {
            bake_plain();
            skip = plain && out.crumpling_plain <= kGoal;
            budget = plain ? out.attempts : UINT32_MAX;
            plain_done = true;
            return;
          }
          other = attempt_bakes(source, destination, count, guided, &guided_report, g, max_attempts,
                                [&](std::uint32_t tried) { return !plain_done || (!skip && tried < budget); }, told);
          // Scored unless already known to be dropped (below).
          if (other && !(plain_done && (skip || g.attempts > budget))) out.crumpling_guided = morph_crumpling(*other);
        },
        1);
    if (plain && (skip || g.attempts > out.attempts)) other = make_error("not tried");
    if (!other) out.crumpling_guided = -1;
  } else {
    bake_plain();
    if (plain && out.crumpling_plain <= kGoal) return with_path(std::move(plain));
    const std::uint32_t budget = plain ? out.attempts : UINT32_MAX;
    other = attempt_bakes(source, destination, count, guided, &guided_report, g, max_attempts,
                          [&](std::uint32_t tried) { return tried < budget; }, told);
    out.crumpling_guided = other ? morph_crumpling(*other) : -1;
  }
  if (!other || (plain && out.crumpling_plain <= out.crumpling_guided)) return with_path(std::move(plain));
  out.pairs = std::move(g.pairs);
  out.attempts += g.attempts;
  out.feature_points = g.feature_points;
  out.guided = true;
  if (report) *report = guided_report;
  return with_path(std::move(other));
}

}  // namespace rtm
