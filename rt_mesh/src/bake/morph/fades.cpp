// The fade schedule (fades.h).
#include "fades.h"

namespace rtm::morph_detail {

void schedule_fades(MorphMesh& m) {
  const double thr = m.threshold;
  const std::size_t nu = m.decide0.size();
  std::vector<std::pair<double, std::uint32_t>> leave, arrive;
  std::size_t both = 0;
  for (std::uint32_t u = 0; u < nu; ++u) {
    const double d0 = m.decide0[u], d1 = m.decide1[u];
    const bool at0 = d0 >= thr, at1 = d1 >= thr;
    if (at0 && at1) ++both;
    else if (at0) leave.emplace_back((d0 - thr) / (d0 - d1), u);   // the paper's crossing time
    else if (at1) arrive.emplace_back((thr - d0) / (d1 - d0), u);
  }
  if (leave.empty() && arrive.empty()) return;
  std::sort(leave.begin(), leave.end()), std::sort(arrive.begin(), arrive.end());
  const double K = double(both), L = double(leave.size()), E = double(arrive.size());
  const double n0 = std::max(1.0, K + L), n1 = std::max(1.0, K + E);
  auto target = [&](double t) { return n0 * std::pow(n1 / n0, t); };
  // Present leaving / arriving counts at t, both monotone, summing to target.
  auto leaving = [&](double t) {
    return n0 >= n1 ? std::clamp(target(t) - K - E * t, 0.0, L) : L * (1 - t);
  };
  auto arriving = [&](double t) {
    return n0 >= n1 ? E * t : std::clamp(target(t) - K - L * (1 - t), 0.0, E);
  };
  // Invert by bisection: the k-th to leave goes when leaving(t) < L - k - 1/2.
  auto invert = [](auto&& f, double y, bool decreasing) {
    double lo = 0, hi = 1;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      if ((f(mid) > y) == decreasing) lo = mid;
      else hi = mid;
    }
    return 0.5 * (lo + hi);
  };
  for (std::size_t k = 0; k < leave.size(); ++k) {
    const double tau = std::clamp(invert(leaving, L - double(k) - 0.5, true), 1e-6, 1 - 1e-6);
    const std::uint32_t u = leave[k].second;
    m.decide0[u] = float(thr + tau), m.decide1[u] = float(thr - (1 - tau));
  }
  for (std::size_t k = 0; k < arrive.size(); ++k) {
    const double tau = std::clamp(invert(arriving, double(k) + 0.5, false), 1e-6, 1 - 1e-6);
    const std::uint32_t u = arrive[k].second;
    m.decide0[u] = float(thr - tau), m.decide1[u] = float(thr + (1 - tau));
  }
}

}  // namespace rtm::morph_detail
