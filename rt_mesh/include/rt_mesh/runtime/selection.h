// rt_mesh/runtime/selection.h — what the connectivity is built for
// (docs/DESIGN.md "select"): a small value type the renderer posts and the
// rebuild consumes. Copy it, compare it; any thread.
#pragma once

namespace rtm {

struct Selection {
  float level = 1.0f;    ///< LOD level in [0, 1]; 1 = full detail (kept_vertices); morph assets ignore it
  float morph_t = 0.0f;  ///< morph parameter in [0, 1]; the shown positions use this t
  friend bool operator==(const Selection&, const Selection&) = default;
};

}  // namespace rtm
