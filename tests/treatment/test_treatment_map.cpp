// The treatment map (core/treatment): strokes of the pad over a plate and the door, what they leave.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "avt/base/error.h"
#include "avt/geometry/door_panel.h"
#include "avt/treatment/treatment_map.h"
#include "test_support.h"

using avt::treatment::ContactSample;
using avt::treatment::Quantity;
using avt::treatment::TreatmentMap;
using avt::treatment::TreatmentParams;

namespace {

// A flat plate in its frame: x in [-0.2, 0.2], y in [-0.1, 0.1], z = 0, outward normal +z; two
// big triangles (the map cuts them itself).
avt::geometry::Mesh Plate() {
  avt::geometry::Mesh m;
  m.positions = {{-0.2f, -0.1f, 0.0f}, {0.2f, -0.1f, 0.0f}, {0.2f, 0.1f, 0.0f}, {-0.2f, 0.1f, 0.0f}};
  m.normals.assign(4, Eigen::Vector3f::UnitZ());
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

// A straight stroke in W's x at height `height` over the plate (tool axis -z), from x0 to x1 at
// `speed`, sampled every `dt`; X_BW places the plate.
int Stroke(TreatmentMap* map, const Eigen::Isometry3d& X_BW, double t0, double x0, double x1, double y, double speed,
           double force, double height = 0.002, double dt = 0.01) {
  int treated = 0;
  const int steps = static_cast<int>(std::round(std::abs(x1 - x0) / speed / dt));
  for (int k = 0; k <= steps; ++k) {
    ContactSample s;
    s.t = t0 + k * dt;
    s.X_BW = X_BW;
    const double x = x0 + (x1 - x0) * k / steps;
    s.tcp_B = X_BW * Eigen::Vector3d(x, y, height);
    s.axis_B = X_BW.linear() * Eigen::Vector3d(0, 0, -1);
    s.has_force = true;
    s.force_n = force;
    treated += map->Add(s);
  }
  return treated;
}

}  // namespace

TEST_CASE("a straight stroke treats a band of the pad's width, each element for as long as the pad was over it") {
  TreatmentParams p;  // the paper's 29 mm pad, 6 mm elements
  TreatmentMap map(Plate(), p);
  CHECK(map.size() > 2000);
  const double r = 0.5 * p.pad_diameter, v = 0.02, F = 5.0, dt = 0.01;
  CHECK(Stroke(&map, Eigen::Isometry3d::Identity(), 0.0, -0.15, 0.15, 0.0, v, F) > 0);

  // across the stroke, away from its ends: every element whose centroid is within r of the line
  double lo = 1.0, hi = -1.0;
  int checked = 0;
  for (size_t e = 0; e < map.size(); ++e) {
    const Eigen::Vector3f c = map.centroid(e);
    if (std::abs(c.x()) > 0.1) continue;
    const double y = c.y();
    if (map.dwell(e) > 0.0f) {
      lo = std::min(lo, y);
      hi = std::max(hi, y);
      // the chord of the disc at this offset, at the stroke's speed
      const double expected = 2.0 * std::sqrt(r * r - y * y) / v;
      CHECK(std::abs(map.dwell(e) - expected) <= 1.5 * dt + 1e-6);
      CHECK(map.force_time(e) == doctest::Approx(F * map.dwell(e)).epsilon(1e-4));
      CHECK(map.passes(e) == 1u);
      ++checked;
    } else {
      CHECK(std::abs(y) > r - 1e-6);  // untreated only outside the disc's reach
    }
  }
  CHECK(checked > 200);
  // the band: the pad's width, within one element
  const double width = hi - lo;
  MESSAGE("band width " << width * 1e3 << " mm (element centroids), pad " << 2 * r * 1e3 << " mm");
  CHECK(width <= 2.0 * r);
  CHECK(width >= 2.0 * r - p.element_size);
}

TEST_CASE("out of contact nothing is treated: no force, too little force, or the pad away from the surface") {
  TreatmentParams p;
  TreatmentMap map(Plate(), p);
  const auto I = Eigen::Isometry3d::Identity();
  CHECK(Stroke(&map, I, 0.0, -0.1, 0.1, 0.0, 0.02, 0.0) == 0);                       // no force
  CHECK(Stroke(&map, I, 20.0, -0.1, 0.1, 0.0, 0.02, 0.5 * p.contact_force) == 0);   // below the contact force
  CHECK(Stroke(&map, I, 40.0, -0.1, 0.1, 0.0, 0.02, 5.0, 0.03) == 0);               // 3 cm above: a force, but not this surface's
  CHECK(Stroke(&map, I, 60.0, -0.1, 0.1, 0.0, 0.02, 5.0, -0.03) == 0);              // 3 cm behind it
  ContactSample s;  // a sample without an F/T reading
  s.t = 100.0;
  s.tcp_B = Eigen::Vector3d(0, 0, 0.002);
  s.axis_B = -Eigen::Vector3d::UnitZ();
  s.force_n = 5.0;
  CHECK(map.Add(s) == 0);
  s.has_force = true;
  s.t = 100.01;
  s.axis_B = Eigen::Vector3d::UnitZ();  // the tool pointing away: the plate's back is not its face
  CHECK(map.Add(s) == 0);
  s.t = 100.02;
  s.force_n = std::nan("");
  s.axis_B = -Eigen::Vector3d::UnitZ();
  CHECK(map.Add(s) == 0);
  CHECK(map.MaxValue(Quantity::kDwell) == 0.0);
  CHECK(map.ComputeCoverage().treated == 0.0);
}

TEST_CASE("passes: the same line twice is two passes; sliding on is one; a lift shorter than pass_gap is not a new pass") {
  TreatmentParams p;
  TreatmentMap map(Plate(), p);
  const auto I = Eigen::Isometry3d::Identity();
  Stroke(&map, I, 0.0, -0.15, 0.15, 0.0, 0.02, 5.0);
  Stroke(&map, I, 20.0, 0.15, -0.15, 0.0, 0.02, 5.0);  // and back
  size_t centre = map.size();
  for (size_t e = 0; e < map.size(); ++e) {
    if (std::abs(map.centroid(e).x()) < 0.01 && std::abs(map.centroid(e).y()) < 0.003) centre = e;
  }
  REQUIRE(centre < map.size());
  CHECK(map.passes(centre) == 2u);
  CHECK(map.dwell(centre) == doctest::Approx(2 * 0.029 / 0.02).epsilon(0.03));
  // still on one spot, with a 0.1 s dip in the force: one more pass, not two
  TreatmentMap still(Plate(), p);
  for (int k = 0; k < 100; ++k) {
    ContactSample s;
    s.t = 0.01 * k;
    s.tcp_B = Eigen::Vector3d(0, 0, 0.002);
    s.axis_B = -Eigen::Vector3d::UnitZ();
    s.has_force = true;
    s.force_n = (k >= 40 && k < 50) ? 0.0 : 5.0;
    still.Add(s);
  }
  size_t under = still.size();
  for (size_t e = 0; e < still.size(); ++e) {
    if (still.centroid(e).head<2>().norm() < 0.003) under = e;
  }
  REQUIRE(under < still.size());
  CHECK(still.passes(under) == 1u);
  CHECK(still.dwell(under) == doctest::Approx(0.89).epsilon(0.02));  // 90 samples in contact, the first adds no time
}

TEST_CASE("the map is on the workpiece: a moved (re-registered) workpiece takes its map along") {
  TreatmentParams p;
  TreatmentMap map(Plate(), p);
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
  X_BW.translation() = Eigen::Vector3d(0.5, 0.1, 0.27);
  X_BW.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                  Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Stroke(&map, X_BW, 0.0, -0.1, 0.1, 0.05, 0.02, 5.0);
  // then the workpiece is found 4 cm and 15 deg away (re-registered): the same stroke on the
  // workpiece (its coordinates) lands on the same elements
  Eigen::Isometry3d X_BW2 = X_BW;
  X_BW2.translation() += Eigen::Vector3d(0.04, -0.02, 0.01);
  X_BW2.linear() = Eigen::AngleAxisd(0.26, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X_BW2.linear();
  Stroke(&map, X_BW2, 20.0, -0.1, 0.1, 0.05, 0.02, 5.0);
  int touched = 0;
  for (size_t e = 0; e < map.size(); ++e) {
    if (map.dwell(e) == 0.0f) continue;
    ++touched;
    CHECK(std::abs(map.centroid(e).y() - 0.05) <= 0.0145 + 1e-6);  // on the line, in W
    if (std::abs(map.centroid(e).x()) < 0.08) CHECK(map.passes(e) == 2u);
  }
  CHECK(touched > 100);
  // the old pose's stroke, where the workpiece no longer is, treats nothing of it
  TreatmentMap stale(Plate(), p);
  Eigen::Isometry3d lifted = X_BW;
  lifted.translation() += X_BW.linear() * Eigen::Vector3d(0, 0, 0.03);  // the model 3 cm off the real surface
  CHECK(Stroke(&stale, lifted, 0.0, -0.1, 0.1, 0.05, 0.02, 5.0, 0.002 - 0.03) == 0);
}

TEST_CASE("the area to treat, and its coverage against the target band") {
  TreatmentParams p;
  p.target = 5.0;
  p.band = 0.2;
  // a 10 cm x 6 cm rectangle in the plate's middle
  p.area_W = {{-0.05, -0.03, 0.0}, {0.05, -0.03, 0.0}, {0.05, 0.03, 0.0}, {-0.05, 0.03, 0.0}};
  TreatmentMap map(Plate(), p);
  REQUIRE(map.has_area());
  auto c = map.ComputeCoverage();
  CHECK(c.area_m2 == doctest::Approx(0.006).epsilon(0.05));
  CHECK(c.under == doctest::Approx(1.0));
  CHECK(c.treated == 0.0);
  // one stroke along the rectangle's middle: a 29 mm band of 60 mm treated
  Stroke(&map, Eigen::Isometry3d::Identity(), 0.0, -0.1, 0.1, 0.0, 0.02, 5.0);
  c = map.ComputeCoverage();
  CHECK(c.treated == doctest::Approx(0.029 / 0.06).epsilon(0.12));
  CHECK(c.within + c.under + c.over == doctest::Approx(1.0));
  // 5 N for the chord's time: the middle of the band gets 5 x 1.45 = 7.25 N s (over), its edges less
  CHECK(c.over > 0.05);
  CHECK(c.within > 0.02);
  CHECK(c.under > 0.5);
  // a polygon of two points is refused, naming the field
  TreatmentParams bad = p;
  bad.area_W.resize(2);
  CHECK_THROWS_WITH_AS(TreatmentMap(Plate(), bad), doctest::Contains("treatment.area"), avt::ConfigError);
  bad = p;
  bad.pad_diameter = -1.0;
  CHECK_THROWS_WITH_AS(TreatmentMap(Plate(), bad), doctest::Contains("treatment.pad_diameter"), avt::ConfigError);
}

TEST_CASE("a sample allocates nothing") {
  TreatmentMap map(Plate(), TreatmentParams{});
  ContactSample s;
  s.tcp_B = Eigen::Vector3d(0, 0, 0.002);
  s.axis_B = -Eigen::Vector3d::UnitZ();
  s.has_force = true;
  s.force_n = 5.0;
  map.Add(s);
  avt::test::AllocationCounter counter;
  int treated = 0;
  for (int k = 1; k < 200; ++k) {
    s.t = 0.01 * k;
    s.tcp_B.x() = -0.1 + 0.001 * k;
    treated += map.Add(s);
  }
  CHECK(counter.count() == 0u);
  CHECK(treated > 0);
  // a tool anywhere (a bad pose far away) treats nothing and breaks nothing
  s.t = 10.0;
  s.tcp_B = Eigen::Vector3d(1e30, -1e30, 1e25);
  CHECK(map.Add(s) == 0);
}

TEST_CASE("saved and loaded: the same map back; a damaged, cut or foreign file is refused, naming it") {
  const auto dir = std::filesystem::temp_directory_path() / "avt_test_treatment";
  std::filesystem::remove_all(dir);
  TreatmentParams p;
  p.area_W = {{-0.05, -0.03, 0.0}, {0.05, -0.03, 0.0}, {0.05, 0.03, 0.0}, {-0.05, 0.03, 0.0}};
  TreatmentMap map(Plate(), p);
  Stroke(&map, Eigen::Isometry3d::Identity(), 0.0, -0.1, 0.1, 0.0, 0.02, 5.0);
  const auto file = dir / "session.treatment";
  map.Save(file);
  CHECK(!std::filesystem::exists(dir / "session.treatment.tmp"));

  const TreatmentMap alone = TreatmentMap::LoadFile(file);
  REQUIRE(alone.size() == map.size());
  CHECK(alone.fingerprint() == map.fingerprint());
  CHECK(alone.has_area());
  size_t same = 0;
  for (size_t e = 0; e < map.size(); ++e) {
    same += alone.dwell(e) == map.dwell(e) && alone.force_time(e) == map.force_time(e) &&
            alone.passes(e) == map.passes(e) && alone.in_area(e) == map.in_area(e) && alone.centroid(e) == map.centroid(e);
  }
  CHECK(same == map.size());
  CHECK(alone.ComputeCoverage().within == doctest::Approx(map.ComputeCoverage().within));

  // continued: a new session on the same workpiece starts from it and adds to it
  TreatmentMap next(Plate(), p);
  next.Load(file);
  Stroke(&next, Eigen::Isometry3d::Identity(), 0.0, -0.1, 0.1, 0.0, 0.02, 5.0);
  CHECK(next.MaxValue(Quantity::kPasses) == 2.0);

  std::string bytes;
  {
    std::ifstream f(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  auto refused = [&](const std::filesystem::path& f, const char* why) {
    INFO(f.string() << ": " << why);
    try {
      (void)TreatmentMap::LoadFile(f);
      FAIL("loaded");
    } catch (const avt::ConfigError& e) {
      CHECK(std::string(e.what()).find(f.string()) != std::string::npos);
      CHECK(std::string(e.what()).find(why) != std::string::npos);
    }
  };
  refused(write("cut.treatment", bytes.substr(0, bytes.size() / 2)), "cut short");
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x10;
  refused(write("flipped.treatment", flipped), "checksum");
  refused(write("csv.treatment", "t,x,y\n1,2,3\n"), "header");
  refused(write("empty.treatment", ""), "header");
  // a corner far beyond any workpiece, its checksum made right (a fuzz finding: the grid's size
  // overflowed an int): refused
  std::string far = bytes;
  const size_t header = 8 + 4 + 4 + 9 * 8 + 1 + 8 + 8 + 8 + 8;
  const float huge = 3.2e33f;
  std::memcpy(&far[header], &huge, 4);
  const uint64_t sum = avt::treatment::MapChecksum(far.data(), far.size() - 8);
  std::memcpy(&far[far.size() - 8], &sum, 8);
  refused(write("far.treatment", far), "beyond 10 km");
  // another workpiece: the loaded map is not this one's
  avt::geometry::Mesh other = Plate();
  other.positions[2].x() = 0.25f;
  TreatmentMap foreign(other, p);
  CHECK_THROWS_WITH_AS(foreign.Load(file), doctest::Contains("another workpiece"), avt::ConfigError);
  CHECK(foreign.MaxValue(Quantity::kDwell) == 0.0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the door: element sizes, a stroke across the style line stays on the surface's side") {
  const avt::geometry::Mesh door = avt::geometry::DoorPanel().MakeMesh();
  TreatmentParams p;
  TreatmentMap map(door, p);
  MESSAGE("door: " << door.num_triangles() << " triangles -> " << map.size() << " elements");
  float longest = 0.0f;
  for (size_t e = 0; e < map.size(); ++e) {
    const auto* c = &map.corners()[3 * e];
    longest = std::max({longest, (c[1] - c[0]).norm(), (c[2] - c[1]).norm(), (c[0] - c[2]).norm()});
    CHECK(map.normal(e).z() > 0.5f);  // outward, as the vertex normals say
  }
  CHECK(longest <= p.element_size + 1e-6);
  // a stroke in v (across the style line), the tool along the surface normal 2 mm out
  const avt::geometry::DoorPanel panel;
  for (int k = 0; k <= 500; ++k) {
    const double v = -0.1 + 0.2 * k / 500.0;  // 20 cm at 2 cm/s
    ContactSample s;
    s.t = 0.02 * k;
    const Eigen::Vector3d n = panel.Normal(0.0, v);
    s.tcp_B = Eigen::Vector3d(0.0, v, panel.Height(0.0, v)) + 0.002 * n;
    s.axis_B = -n;
    s.has_force = true;
    s.force_n = 5.0;
    map.Add(s);
  }
  double umin = 1, umax = -1;
  for (size_t e = 0; e < map.size(); ++e) {
    if (map.dwell(e) == 0.0f || std::abs(map.centroid(e).y()) > 0.05) continue;
    umin = std::min<double>(umin, map.centroid(e).x());
    umax = std::max<double>(umax, map.centroid(e).x());
  }
  CHECK(umax - umin <= p.pad_diameter);
  CHECK(umax - umin >= p.pad_diameter - p.element_size);
}
