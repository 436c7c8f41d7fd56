// The treatment map (core/treatment): building it on the door, one period's Add (in contact along
// a stroke, and out of contact), the GUI's copy and colouring, the coverage, the report's top view;
// and the default automatic run with the map against without it.
#include <chrono>
#include <optional>

#include "avt/app/cell_run.h"
#include "avt/app/treatment_run.h"
#include "avt/app/treatment_view.h"
#include "avt/config/cell_config.h"
#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh.h"
#include "avt/treatment/exchange.h"
#include "avt/treatment/treatment_map.h"
#include "bench.h"

namespace avt::bench {

namespace {

double Seconds(const std::chrono::steady_clock::time_point& since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int BenchTreatment() {
  const auto cell = config::LoadCellConfig(std::filesystem::path(AVT_SOURCE_DIR) / "assets/cells/default.toml");
  const geometry::Mesh mesh = geometry::LoadMesh(cell.workpiece.mesh);
  const treatment::TreatmentParams params = app::TreatmentParamsOf(cell);
  auto t0 = std::chrono::steady_clock::now();
  treatment::TreatmentMap map(mesh, params);
  const double build_s = Seconds(t0);
  std::printf("treatment: the map on the default cell's door (%zu triangles -> %zu elements of <= %.0f mm, pad %.0f mm)\n",
              mesh.num_triangles(), map.size(), params.element_size * 1e3, params.pad_diameter * 1e3);
  std::printf("machine: %u hardware threads; Add timed in batches of 100 periods, 2000 batches\n",
              std::thread::hardware_concurrency());
  std::printf("%-52s %8.1f ms\n", "build (cut, index, area)", build_s * 1e3);

  // a stroke on the door at 20 mm/s, one sample per 10 ms control period, the pad pressing 5 N
  const geometry::DoorPanel door;
  const Eigen::Isometry3d X_BW = [&] {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(cell.workpiece.X_BO.rpy[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(cell.workpiece.X_BO.xyz[0], cell.workpiece.X_BO.xyz[1], cell.workpiece.X_BO.xyz[2]);
    return X;
  }();
  constexpr int kPath = 8192;
  std::vector<treatment::ContactSample> stroke(kPath);
  for (int k = 0; k < kPath; ++k) {
    const double u = -0.4 + 0.8 * std::fmod(k * 0.0002, 1.0), v = 0.05 * std::sin(k * 0.001);
    const Eigen::Vector3d n = door.Normal(u, v);
    treatment::ContactSample& s = stroke[static_cast<size_t>(k)];
    s.X_BW = X_BW;
    s.tcp_B = X_BW * (Eigen::Vector3d(u, v, door.Height(u, v)) + 0.002 * n);
    s.axis_B = X_BW.linear() * -n;
    s.has_force = true;
    s.force_n = 5.0;
  }
  int touched = 0;
  double t = 0.0;
  auto report = [](const char* name, const Figures& f, const char* extra = "") {
    std::printf("%-52s median %7.2f us  p99 %7.2f us  allocations/call %.3f%s\n", name, f.median_ns * 1e-3,
                f.p99_ns * 1e-3, f.allocations_per_call, extra);
  };
  const Figures in_contact = Measure([&](int i) {
    treatment::ContactSample s = stroke[static_cast<size_t>(i % kPath)];
    s.t = (t += 0.01);
    touched += map.Add(s);
  });
  char extra[80];
  std::snprintf(extra, sizeof extra, "  (%.0f elements under the pad per period)", touched / (2100.0 * 100.0));
  report("Add, in contact (a stroke along the door)", in_contact, extra);
  const Figures off = Measure([&](int i) {
    treatment::ContactSample s = stroke[static_cast<size_t>(i % kPath)];
    s.t = (t += 0.01);
    s.force_n = 0.0;
    map.Add(s);
  });
  report("Add, out of contact", off);

  // the GUI's side, every ~0.1 s: the exchange's copy, the colours, the coverage
  treatment::MapExchange exchange(0.0);
  std::optional<treatment::TreatmentMap> copy;
  exchange.Publish(map, true);
  exchange.TakeIfNewer(&copy);
  auto time_ms = [](auto&& call, int n) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) call();
    return Seconds(start) * 1e3 / n;
  };
  const double publish = time_ms([&] {
    treatment::ContactSample s = stroke[0];  // a change, so that there is something to copy
    s.t = (t += 0.01);
    map.Add(s);
    exchange.Publish(map, true);
    exchange.TakeIfNewer(&copy);
  }, 20);
  std::vector<std::array<float, 3>> rgb(map.size());
  const app::TreatmentShading shading;
  const double range = app::DefaultRange(map, shading.quantity);
  const double colour = time_ms([&] {
    for (size_t e = 0; e < map.size(); ++e) app::ElementColor(map, e, shading, range, &rgb[e]);
  }, 20);
  const double coverage = time_ms([&] { (void)map.ComputeCoverage(); }, 20);
  const double top = time_ms([&] { (void)app::RenderTreatmentTopView(map, shading); }, 3);
  std::printf("%-52s %8.2f ms\n", "publish + take (the GUI's copy of the values)", publish);
  std::printf("%-52s %8.2f ms\n", "colour every element (before the upload)", colour);
  std::printf("%-52s %8.2f ms\n", "coverage of the area to treat", coverage);
  std::printf("%-52s %8.1f ms\n", "the report's top view (960 px, on the CPU)", top);
  const auto file = std::filesystem::temp_directory_path() / "avt_bench.treatment";
  const double save = time_ms([&] { map.Save(file); }, 3);
  const double load = time_ms([&] { (void)treatment::TreatmentMap::LoadFile(file); }, 3);
  std::printf("%-52s %8.1f ms  (%.1f MB)\n", "save (write, rename)", save, std::filesystem::file_size(file) / 1e6);
  std::printf("%-52s %8.1f ms\n", "load (read, checksum, checks, index)", load);
  std::filesystem::remove(file);

  // the default automatic run (60 s of cell time, simulated): with the map against without
  for (int pass = 0; pass < 2; ++pass) {
    for (bool on : {false, true}) {
      auto c = cell;
      c.treatment.enabled = on;
      app::CellRunOptions run;
      run.duration_s = 60.0;
      const auto s = app::RunCell(c, run, {});
      std::printf("default automatic run, 60 s simulated, map %-3s (pass %d)   %8.3f s wall\n", on ? "on" : "off", pass + 1,
                  s.wall_s);
    }
  }
  return 0;
}

}  // namespace avt::bench
