// Shared pieces of avteleop-bench.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace avt::bench {

struct Figures {
  double median_ns;
  double p99_ns;
  double allocations_per_call;
};

// Times `call` in batches of `batch` calls (so the clock's own ~20 ns cost is spread out) and
// returns the per-call median and 99th percentile over the batches.
template <typename Call>
std::pair<double, double> TimeBatches(Call&& call, int batches, int batch) {
  std::vector<double> per_call;
  per_call.reserve(static_cast<size_t>(batches));
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < batch; ++i) call(b * batch + i);
    const auto t1 = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / batch);
  }
  std::sort(per_call.begin(), per_call.end());
  return {per_call[per_call.size() / 2], per_call[per_call.size() * 99 / 100]};
}

int BenchKinematics();
int BenchController();
int BenchDistance();

}  // namespace avt::bench
