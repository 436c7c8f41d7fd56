// The treatment map of real runs (docs/TREATMENT.md): the default automatic run's map, its file,
// the report's figure and numbers; a bumped and re-registered door keeps its map on the door; a
// saved session continued; bad [treatment] sections refused; the map in the AV scene (a golden).
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "avt/app/cell_run.h"
#include "avt/app/report.h"
#include "avt/app/snapshot.h"
#include "avt/app/treatment_finish.h"
#include "avt/app/treatment_run.h"
#include "avt/app/treatment_view.h"
#include "avt/base/error.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/rpy.h"
#include "golden.h"
#include "test_support.h"

using namespace avt;

namespace {

const std::filesystem::path kGolden = avt::test::TestDataDir() / "app/golden";

Eigen::Isometry3d Pose(const config::Placement& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = kinematics::RotationFromRpy({p.rpy[0], p.rpy[1], p.rpy[2]});
  X.translation() = Eigen::Vector3d(p.xyz[0], p.xyz[1], p.xyz[2]);
  return X;
}

}  // namespace

TEST_CASE("the default automatic run: the map lies under the tool where it pressed, saved beside the log, in the report") {
  const auto dir = avt::test::ScratchDir("treatment_default");
  const auto cell = config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/default.toml");
  REQUIRE(cell.treatment.area_automatic);
  app::CellRunOptions run;
  run.duration_s = 60.0;
  run.treatment_file = dir / "log.treatment";
  const auto summary = app::RunCell(cell, run, dir / "log.csv");
  REQUIRE(summary.has_treatment);
  CHECK(summary.treatment_error.empty());
  CHECK(summary.treatment_file == dir / "log.treatment");
  // the area to treat: the automatic mode's 20 cm x 14 cm rectangle
  CHECK(summary.treatment_has_area);
  CHECK(summary.treatment.area_m2 == doctest::Approx(0.20 * 0.14).epsilon(0.05));
  CHECK(summary.treatment.treated > 0.15);
  CHECK(summary.treatment.within + summary.treatment.under + summary.treatment.over == doctest::Approx(1.0));

  const treatment::TreatmentMap map = treatment::TreatmentMap::LoadFile(dir / "log.treatment");
  const Eigen::Isometry3d X_BW = Pose(cell.workpiece.X_BO);
  const double r = 0.5 * cell.treatment.pad_diameter, h = cell.treatment.element_size;
  // the tool's positions while it pressed (the log's rows with at least the contact force)
  std::vector<Eigen::Vector3d> pressing;
  for (const auto& row : avt::test::ReadCsvLog(dir / "log.csv")) {
    if (!row["force_normal"].empty() && row.Number("force_normal") >= cell.treatment.contact_force) {
      pressing.emplace_back(row.Number("x"), row.Number("y"), row.Number("z"));
    }
  }
  REQUIRE(pressing.size() > 1000);
  size_t treated = 0, far = 0;
  for (size_t e = 0; e < map.size(); ++e) {
    if (map.dwell(e) <= 0.0f) continue;
    ++treated;
    const Eigen::Vector3d c = X_BW * map.centroid(e).cast<double>();
    double nearest = 1e9;
    for (const auto& p : pressing) nearest = std::min(nearest, (c - p).norm());
    if (nearest > r + 0.004) ++far;  // the pad's radius, and the TCP 2 mm off the surface
  }
  CHECK(treated > 500);
  CHECK(far == 0);
  // and every position it pressed at has treated elements under it
  geometry::MeshDistance on(geometry::LoadMesh(cell.workpiece.mesh));
  on.SetPose(X_BW);
  size_t bare = 0;
  for (size_t i = 0; i < pressing.size(); i += 25) {
    double nearest = 1e9;
    for (size_t e = 0; e < map.size(); ++e) {
      if (map.dwell(e) > 0.0f) nearest = std::min(nearest, (X_BW * map.centroid(e).cast<double>() - pressing[i]).norm());
    }
    if (nearest > h + 0.003) ++bare;
  }
  CHECK(bare == 0);

  // the report: the figure and the numbers, the same as the run's
  const auto report = app::WriteReport(dir / "log.csv", dir / "report");
  REQUIRE(report.has_treatment);
  CHECK(report.treatment_within == doctest::Approx(summary.treatment.within));
  CHECK(report.treatment_treated == doctest::Approx(summary.treatment.treated));
  const std::string json = avt::test::ReadFileText(dir / "report/summary.json");
  CHECK(json.find("\"treatment\": {") != std::string::npos);
  CHECK(json.find("\"within_pct\": ") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "report/treatment_band.png"));
  // a deterministic run and a CPU rasteriser: the same pixels every time
  avt::test::CheckGolden(render::ReadPng(dir / "report/treatment.png"), kGolden / "treatment_default_automatic.png",
                         {2, 0.002, 0.5, "the simulated run's map, drawn on the CPU: a micrometre in the run may flip an edge element"});
  avt::test::CheckGolden(render::ReadPng(dir / "report/treatment_band.png"),
                         kGolden / "treatment_default_automatic_band.png",
                         {2, 0.002, 0.5, "the simulated run's map, drawn on the CPU: a micrometre in the run may flip an edge element"});
}

TEST_CASE("experiment 2's map: the profiling path's band on the door (golden), its coverage in the report") {
  const auto dir = avt::test::ScratchDir("treatment_experiment2");
  const auto scenario =
      config::LoadScenarioConfig(avt::test::SourceDir() / "assets/scenarios/experiment2_profiling_path.toml");
  const auto cell = config::LoadCellConfig(scenario.cell);
  app::CellRunOptions run;
  app::ApplyScenario(scenario, &run);
  run.treatment_file = dir / "e2.treatment";
  const auto summary = app::RunCell(cell, run, dir / "e2.csv");
  REQUIRE(summary.has_treatment);
  CHECK(!summary.treatment_has_area);  // the teleoperation cell names none: the whole door
  // the path: 20 cm and ~12.8 cm of strokes under a 29 mm pad, and the discs where it pressed and lifted
  MESSAGE("experiment 2: " << summary.treatment.treated_m2 * 1e4 << " cm2 treated");
  CHECK(summary.treatment.treated_m2 > 0.329 * 0.029 * 0.9);
  CHECK(summary.treatment.treated_m2 < 0.329 * 0.029 + 2 * 3.1416 * 0.0145 * 0.0145 + 0.002);
  const auto report = app::WriteReport(dir / "e2.csv", dir / "report");
  REQUIRE(report.has_treatment);
  CHECK(report.treatment_treated_m2 == doctest::Approx(summary.treatment.treated_m2));
  avt::test::CheckGolden(render::ReadPng(dir / "report/treatment.png"), kGolden / "treatment_experiment2.png",
                         {2, 0.002, 0.5, "the simulated run's map, drawn on the CPU: a micrometre in the run may flip an edge element"});
}

TEST_CASE("a bumped, re-registered door keeps its map on the door, not in the air") {
  const auto scenario = config::LoadScenarioConfig(avt::test::SourceDir() / "assets/scenarios/door_bumped.toml");
  const auto cell = config::LoadCellConfig(scenario.cell);
  treatment::TreatmentMap map(geometry::LoadMesh(cell.workpiece.mesh), app::TreatmentParamsOf(cell));
  app::CellRunOptions run;
  app::ApplyScenario(scenario, &run);
  run.treatment = &map;
  uint64_t version_before = 0, version_after = 0;
  double force_time_before = 0.0;
  run.on_period = [&](const app::CellFrameState& s) {
    if (s.t < 23.9) version_before = s.workpiece_version;
    version_after = s.workpiece_version;
  };
  // the map as it was before the bump: the first press only
  treatment::TreatmentMap before(geometry::LoadMesh(cell.workpiece.mesh), app::TreatmentParamsOf(cell));
  {
    app::CellRunOptions first = run;
    first.duration_s = 23.5;
    first.treatment = &before;
    first.on_period = nullptr;
    app::RunCell(cell, first, {});
  }
  force_time_before = before.MaxValue(treatment::Quantity::kForceTime);
  REQUIRE(force_time_before > 1.0);
  const auto summary = app::RunCell(cell, run, {});
  CHECK(version_after > version_before);  // vision re-registered the door after the bump
  REQUIRE(summary.registration_error_m >= 0.0);
  CHECK(summary.registration_error_m < 0.002);

  // where the door really is at the end (the scenario's move), and where it was
  const Eigen::Isometry3d nominal = Pose(cell.workpiece.X_BO);
  Eigen::Isometry3d truth = nominal;
  const auto& move = scenario.workpiece_moves.at(0);
  truth.translation() += Eigen::Vector3d(move.offset_xyz[0], move.offset_xyz[1], move.offset_xyz[2]);
  truth.linear() = nominal.linear() * kinematics::RotationFromRpy({move.offset_rpy[0], move.offset_rpy[1], move.offset_rpy[2]});
  geometry::MeshDistance real_door(geometry::LoadMesh(cell.workpiece.mesh));
  real_door.SetPose(truth);
  // every treated element, drawn where vision has the door now, lies on the real door; drawn at
  // the pose of the first press (a map kept in B would stay there) it would be a centimetre off
  size_t treated = 0, twice = 0;
  double worst = 0.0, worst_stale = 1e9;
  for (size_t e = 0; e < map.size(); ++e) {
    if (map.dwell(e) <= 0.0f) continue;
    ++treated;
    if (map.passes(e) >= 2) ++twice;
    const Eigen::Vector3d c_W = map.centroid(e).cast<double>();
    worst = std::max(worst, real_door.Query(summary.X_BW_vision * c_W).distance);
    worst_stale = std::min(worst_stale, real_door.Query(nominal * c_W).distance);
  }
  MESSAGE("treated " << treated << " elements, " << twice << " by both presses; on the real door within " << worst * 1e3
                     << " mm (at the old pose: at least " << worst_stale * 1e3 << " mm off)");
  CHECK(treated > 50);
  CHECK(worst < 0.002);
  CHECK(worst_stale > 0.005);  // the check can fail: the old pose is off the real door
  // both presses, at the same stylus position, landed on the same part of the door: the first
  // press's elements got the second's too
  CHECK(twice > 0.5 * static_cast<double>(treated));
  CHECK(map.MaxValue(treatment::Quantity::kForceTime) > 1.5 * force_time_before);
}

TEST_CASE("the automatic mode takes the map and finishes what is under-treated") {
  const auto dir = avt::test::ScratchDir("treatment_finish");
  auto cell = config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/default.toml");
  app::CellRunOptions run;
  run.duration_s = 60.0;
  run.treatment_file = dir / "first.treatment";
  const auto first = app::RunCell(cell, run, {});
  REQUIRE(first.treatment.under > 0.8);  // the outline alone: the rectangle's inside untouched

  const geometry::Mesh mesh = geometry::LoadMesh(cell.workpiece.mesh);
  treatment::TreatmentMap map(mesh, app::TreatmentParamsOf(cell));
  map.Load(dir / "first.treatment");
  const auto plan = app::PlanFinish(map, mesh, Pose(cell.workpiece.X_BO));
  MESSAGE("finishing: " << plan.rows << " rows " << plan.spacing * 1e3 << " mm apart, " << plan.length_m << " m at "
                        << plan.speed * 1e3 << " mm/s for " << plan.force_n << " N, ~" << plan.duration_s << " s");
  CHECK(plan.rows >= 8);
  CHECK(plan.speed <= 0.05);
  CHECK(plan.force_n == doctest::Approx(5.9).epsilon(0.1));  // the settled force of the first run
  // every point of the path 2 mm inside the door (the controller keeps the tool eps_d above it)
  geometry::MeshDistance door(mesh);
  door.SetPose(Pose(cell.workpiece.X_BO));
  for (const auto& q : plan.path_B) {
    const auto c = door.Query(q);
    CHECK(c.distance == doctest::Approx(0.002).epsilon(0.1));
    CHECK(c.side < 0);
  }
  app::CellRunOptions finish;
  finish.duration_s = plan.duration_s;
  finish.treatment_from = dir / "first.treatment";
  const auto second = app::RunCell(app::WithFinishPath(cell, plan), finish, {});
  MESSAGE("the area to treat: within the band " << first.treatment.within * 100 << " % -> " << second.treatment.within * 100
                                                << " %, under " << first.treatment.under * 100 << " % -> "
                                                << second.treatment.under * 100 << " %");
  CHECK(second.min_distance_m > 0.0019);  // the controller's constraint holds on the raster too
  CHECK(second.treatment.treated > 0.99);
  CHECK(second.treatment.under < 0.1);
  CHECK(second.treatment.within > 0.45);
  // a map with no area to treat cannot be finished: said, naming the field
  auto whole = cell;
  whole.treatment.area_B.clear();
  whole.treatment.area_automatic = false;
  treatment::TreatmentMap no_area(mesh, app::TreatmentParamsOf(whole));
  CHECK_THROWS_WITH_AS(app::PlanFinish(no_area, mesh, Pose(cell.workpiece.X_BO)), doctest::Contains("treatment.area"), ConfigError);
}

TEST_CASE("a saved session continued: the second run's treatment adds to the first's") {
  const auto dir = avt::test::ScratchDir("treatment_continue");
  const auto cell = config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/default.toml");
  app::CellRunOptions run;
  run.duration_s = 30.0;
  run.treatment_file = dir / "first.treatment";
  app::RunCell(cell, run, {});
  run.treatment_from = dir / "first.treatment";
  run.treatment_file = dir / "second.treatment";
  app::RunCell(cell, run, {});
  const auto first = treatment::TreatmentMap::LoadFile(dir / "first.treatment");
  const auto second = treatment::TreatmentMap::LoadFile(dir / "second.treatment");
  REQUIRE(first.size() == second.size());
  size_t checked = 0;
  for (size_t e = 0; e < first.size(); ++e) {
    if (first.dwell(e) <= 0.0f) {
      CHECK(second.dwell(e) == 0.0f);  // the same run again touches nothing new
      continue;
    }
    ++checked;
    CHECK(second.force_time(e) == doctest::Approx(2.0 * first.force_time(e)).epsilon(1e-3));
    CHECK(second.passes(e) == 2 * first.passes(e));
  }
  CHECK(checked > 100);
  // another workpiece's map is refused before the run starts, naming the file
  auto other = cell;
  other.treatment.element_size = 0.008;
  run.treatment_file.clear();
  CHECK_THROWS_WITH_AS(app::RunCell(other, run, {}), doctest::Contains("first.treatment"), ConfigError);
}

TEST_CASE("a bad [treatment] is refused naming the file, the field and the line") {
  const auto dir = avt::test::ScratchDir("treatment_config");
  const std::string base = avt::test::ReadFileText(avt::test::SourceDir() / "assets/cells/teleoperation.toml");
  auto refused = [&](const std::string& section, const char* field, const char* why) {
    const auto file = dir / "cell.toml";
    std::string text = base;  // its paths made absolute: the file lives elsewhere
    const std::string assets = (avt::test::SourceDir() / "assets").string() + "/";
    for (size_t at = 0; (at = text.find("\"../", at)) != std::string::npos;) text.replace(at + 1, 3, assets);
    std::ofstream(file) << text << "\n" << section << "\n";
    std::string message;
    try {
      const auto cell = config::LoadCellConfig(file);
      (void)app::TreatmentParamsOf(cell);
    } catch (const ConfigError& e) {
      message = e.what();
    }
    INFO(section << " -> " << message);
    CHECK(message.find("cell.toml") != std::string::npos);
    CHECK(message.find(field) != std::string::npos);
    CHECK(message.find(why) != std::string::npos);
  };
  refused("[treatment]\npad_diameter = -0.029", "treatment.pad_diameter", "must be in");
  refused("[treatment]\nquantity = \"shine\"", "quantity", "one of force_time");
  refused("[treatment]\narea = [0.5, 0.0, 0.27, 0.4, 0.0, 0.27]", "area", "at least 3 points");
  refused("[treatment]\narea = \"everywhere\"", "area", "automatic");
  refused("[treatment]\narea = \"automatic\"", "area", "no [plugins.*.params] has an automatic_path");
  refused("[treatment]\ntarget = 0", "treatment.target", "must be in");
  refused("[treatment]\nshine = 1", "shine", "");
}

TEST_CASE("the map in the AV scene: on the workpiece in the target band's colours (golden)") {
  app::SnapshotOptions o;
  o.cell = avt::test::SourceDir() / "assets/cells/default.toml";
  o.time = 45.0;
  o.width = 640;
  o.height = 360;
  o.cloud_points = 0;
  o.view = "door";
  o.treatment = "band";
  const auto file = avt::test::ScratchDir("treatment_snapshot") / "shot.png";
  const auto r = app::Snapshot(o, file);
  CHECK(r.treatment_drawn > 1000);  // the area's elements, under or not
  avt::test::CheckGolden(render::ReadPng(file), kGolden / "treatment_automatic_t45_band.png",
                         {2, 0.002, 0.5, "a simulated run's pose and map: an edge pixel may move"});
  o.treatment = "shine";
  CHECK_THROWS_WITH_AS(app::Snapshot(o, file), doctest::Contains("force_time, dwell, passes, band"), ConfigError);
}
