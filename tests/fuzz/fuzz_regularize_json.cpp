// libFuzzer target: the `rtmesh regularize` reader (triangulation_json.h) and,
// for inputs it accepts, the triangulation checks and (small inputs) the
// weights with CGAL verification, as the CLI runs them.
#include <cstdint>
#include <string_view>

#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/asset/json.h"
#include "rt_mesh/core/weights.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto t = rtm::parse_triangulation_json(text, "fuzz.json");
  if (!t) return 0;
  auto info = rtm::analyze_triangulation(*t);
  if (!info || t->points.size() > 40) return 0;
  rtm::WeightOptions opt;
  opt.method = (size & 1) ? rtm::WeightMethod::lp : rtm::WeightMethod::automatic;
  (void)rtm::regularize(*t, opt);
  return 0;
}
