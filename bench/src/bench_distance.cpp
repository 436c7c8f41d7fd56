// {d, n} on the door mesh: one MeshDistance::Measure, as the controller asks for it every period.
#include <random>

#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh_distance.h"
#include "bench.h"

namespace avt::bench {

int BenchDistance() {
  const auto mesh = geometry::DoorPanel().MakeMesh();
  geometry::MeshDistance distance(mesh);
  std::printf("distance: MeshDistance::Measure on the door panel (%zu triangles, BVH depth %d)\n",
              distance.num_triangles(), distance.depth());
  std::printf("machine: %u hardware threads; batches of 100 queries, 2000 batches\n",
              std::thread::hardware_concurrency());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.45, 0.45), v(-0.3, 0.3), h(0.0, 0.05);
  constexpr int kSamples = 4096;
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < kSamples; ++k) points.emplace_back(u(rng), v(rng), h(rng));
  // a tool path: 1 mm steps along a line 5 mm above the surface (consecutive queries are close)
  std::vector<Eigen::Vector3d> path;
  const geometry::DoorPanel door;
  for (int k = 0; k < kSamples; ++k) {
    const double s = -0.4 + 0.8 * k / kSamples;
    path.push_back(Eigen::Vector3d(s, 0.5 * s, door.Height(s, 0.5 * s)) + 0.005 * door.Normal(s, 0.5 * s));
  }
  volatile double sink = 0.0;
  double d;
  Eigen::Vector3d n;
  int32_t hint = -1;
  auto report = [&](const char* name, auto&& query) {
    const Figures f = Measure(query);
    std::printf("%-44s median %7.1f ns  p99 %7.1f ns  allocations/query %.3f\n", name, f.median_ns, f.p99_ns,
                f.allocations_per_call);
  };

  report("random points within 5 cm of the door", [&](int i) {
    distance.Measure(points[static_cast<size_t>(i % kSamples)], &d, &n);
    sink = sink + d;
  });
  report("along a tool path, previous triangle as hint", [&](int i) {
    distance.Measure(path[static_cast<size_t>(i % kSamples)], &d, &n, &hint);
    sink = sink + d;
  });
  // the same queries by brute force, for scale
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) sink = sink + distance.BruteForce(points[static_cast<size_t>(i)]).distance;
  const double brute = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / 200;
  std::printf("%-44s mean   %7.0f ns\n", "brute force over every triangle", brute);
  return 0;
}

}  // namespace avt::bench
