// libFuzzer target: the morph control-pairs reader (`rtmesh morph-bake
// --pairs`, asset/json.h parse_pairs_json). Every accepted pair must be finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "rt_mesh/asset/json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto pairs = rtm::parse_pairs_json(text, "fuzz.pairs.json");
  if (!pairs) return 0;
  for (const auto& p : *pairs)
    if (!std::isfinite(p.source.x) || !std::isfinite(p.source.y) || !std::isfinite(p.source.z) ||
        !std::isfinite(p.destination.x) || !std::isfinite(p.destination.y) || !std::isfinite(p.destination.z))
      std::abort();
  return 0;
}
