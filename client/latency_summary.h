#ifndef POSESTREAM_CLIENT_LATENCY_SUMMARY_H_
#define POSESTREAM_CLIENT_LATENCY_SUMMARY_H_

#include <string>
#include <vector>

namespace posestream::client {

// Percentiles of latencies (ms), nearest-rank.
struct LatencySummary {
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
  static LatencySummary Of(std::vector<double> ms);
  std::string Json() const;  // {"p50": .., "p90": .., "p99": .., "max": ..}
};

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_LATENCY_SUMMARY_H_
