// Shared pieces of avteleop-bench.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "avt/alloc_counter.h"

namespace avt::bench {

struct Figures {
  double median_ns;
  double p99_ns;
  double allocations_per_call;
};

// The p-quantile (0..1) of `v` (sorted here), 0 for none.
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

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
  if (per_call.empty()) return {0.0, 0.0};
  std::sort(per_call.begin(), per_call.end());
  return {per_call[per_call.size() / 2], per_call[per_call.size() * 99 / 100]};
}

// Warms up with `warmup` batches, then times 2000 batches of 100 calls with the allocation counter
// on: the per-call median, 99th percentile and heap allocations. The same protocol for every bench.
template <typename Call>
Figures Measure(Call&& call, int warmup = 100) {
  constexpr int kBatches = 2000, kBatch = 100;
  if (warmup > 0) TimeBatches(call, warmup, kBatch);
  test::AllocationCounter counter;
  const auto [median, p99] = TimeBatches(call, kBatches, kBatch);
  return {median, p99, static_cast<double>(counter.count()) / (kBatches * kBatch)};
}

int BenchKinematics();
int BenchController();
int BenchDistance();
int BenchHaptics();
int BenchRender();
int BenchRenderXr();  // render --xr
int BenchRegistration(bool peers);  // peers: PCL's and Open3D's ICP too (minutes)
int BenchCell();
// camera_hz 0: the cell's own; display_stride < 0: the cell's ([vision] display_stride)
int BenchCellVision(double seconds, double camera_hz, int display_stride);
int BenchLink(const char* self);  // starts `self link-peer` as the station
int BenchLinkPeer(double seconds, const char* credentials);
int BenchRsi(long cycles);  // KUKA RSI's reply time against the simulated controller
int BenchWakeup(double seconds);
int BenchRecord();  // a run recorded as MCAP: size, and the loop with and without
int BenchTreatment();  // the treatment map: build, Add per period, the GUI's copy, the report's view

}  // namespace avt::bench
