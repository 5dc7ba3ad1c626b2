// walkthrough/stats.h — what the run measures: frame times, change-to-shown
// latency, resident memory (the --soak check).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace walkthrough {

/// Resident memory of this process (/proc/self/statm), MiB; 0 where unknown.
double resident_mb();

struct Summary {
  std::vector<std::pair<int, double>> rss;  // (frame, MiB) every --rss-every frames
  std::vector<double> frame_ms;
  std::vector<double> latency_frames, latency_ms;
  std::uint64_t changes = 0, pending_at_end = 0;
  double png_seconds = 0;
};

double mean(const std::vector<double>& v);
double percentile(std::vector<double> v, double p);
double max_of(const std::vector<double>& v);

}  // namespace walkthrough
