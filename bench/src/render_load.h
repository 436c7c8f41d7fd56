// The render load of the real-time benchmarks (haptics, rsi): a thread busy 25 ms of every 33 ms
// frame with distance queries over a 20 000-point cloud, a stand-in for the renderer's CPU use.
#pragma once

#include <atomic>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "avt/geometry/mesh_distance.h"

namespace avt::bench {

inline void RenderLoad(const geometry::MeshDistance& surface, const std::atomic<bool>& stop,
                       std::atomic<uint64_t>* frames = nullptr) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::vector<Eigen::Vector3d> cloud(20000);
  for (auto& p : cloud) p = Eigen::Vector3d(u(rng), u(rng), 0.1 + 0.2 * u(rng));
  auto next = std::chrono::steady_clock::now();
  volatile double sink = 0.0;
  while (!stop.load()) {
    next += std::chrono::microseconds(33333);
    const auto busy_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(25);
    size_t i = 0;
    while (std::chrono::steady_clock::now() < busy_until) sink = sink + surface.Query(cloud[i++ % cloud.size()]).distance;
    if (frames) frames->fetch_add(1);
    std::this_thread::sleep_until(next);
  }
}

}  // namespace avt::bench
