// The treatment map: which parts of the workpiece the pad has polished, for how long, how often
// and how hard (issue 22). Polishing, sanding and grinding are judged by uniformity; the paper's
// operator had to remember where the pad had been. This module accumulates it.
//
// The model (our choice; the paper has none):
// - The workpiece's surface is cut into elements: the triangles of its mesh, each split into n^2
//   smaller ones (n = ceil(longest edge / element_size)), in the workpiece's own frame W. The map
//   lives in W, so a re-registration (a new X_BW) moves it with the workpiece.
// - The pad is a disc of `pad_diameter` centred on the tool's axis (the TCP's z axis, the approach
//   axis the controller aligns with n). An element is under the pad when its centroid lies within
//   the disc's radius of that axis, at most `reach` from the TCP along it (either way: the pad's
//   thickness and its compression), and its outward normal faces the tool (within 60 deg).
// - The pad is in contact when the compensated F/T force pressing along the surface normal is at
//   least `contact_force`; out of contact nothing is added, wherever the tool is.
// - Per element, while under the pad in contact: dwell time (s), force x time (N s: the pad's whole
//   normal force integrated over the time the element was under it; with a uniform pressure this
//   is the pressure-time integral times the pad's area — Preston's law's stand-in for removed
//   material, without the speed term), and passes (times it came under the pad after being free of
//   it for more than `pass_gap`).
// - A target band on one quantity (default force x time, target +- band) sorts the elements of
//   the area to treat (a polygon on the workpiece; none: all of it) into under, within, over.
//
// Add() allocates nothing and takes no lock; it still runs off the control loop (the journal's
// writer thread, or between periods in simulated time: app/src/treatment_run.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"

namespace avt::treatment {

enum class Quantity : int { kForceTime = 0, kDwell = 1, kPasses = 2 };
inline constexpr int kQuantities = 3;
const char* QuantityName(Quantity quantity);   // "force_time", "dwell", "passes"
const char* QuantityLabel(Quantity quantity);  // "force x time", "dwell", "passes"
const char* QuantityUnit(Quantity quantity);   // "N s", "s", ""
bool ParseQuantity(std::string_view name, Quantity* quantity);

struct TreatmentParams {
  double pad_diameter = 0.029;   // m: the paper's disc
  double contact_force = 1.0;    // N: the pressing force from which the pad is in contact
  double reach = 0.006;          // m along the tool axis from the TCP, either way
  double element_size = 0.006;   // m: the longest edge of an element, at most
  double pass_gap = 0.2;         // s free of the pad before coming back under it is a new pass
  double max_step = 0.05;        // s: a longer time between two samples counts as this (a gap)
  Quantity band_quantity = Quantity::kForceTime;
  double target = 5.0;           // of band_quantity: N s, s or passes
  double band = 0.2;             // within target x (1 +- band)
  // The area to treat, a closed polygon (the last point joins the first) in W; empty: the whole
  // workpiece. An element is in it when its centroid, projected on the polygon's plane, is inside,
  // within `area_depth` of the plane and facing along it.
  std::vector<Eigen::Vector3d> area_W;
  double area_depth = 0.02;      // m
};

// The map file's checksum (FNV-1a, 64 bits) of its bytes before the last 8 (tools, the fuzzer).
uint64_t MapChecksum(const void* data, size_t size);

// Throws avt::ConfigError naming `source` and the field when a parameter is out of its range.
void ValidateParams(const TreatmentParams& params, const std::string& source);

// One period as the map needs it, everything in B.
struct ContactSample {
  double t = 0.0;                                            // s
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();    // the workpiece where vision has it
  Eigen::Vector3d tcp_B = Eigen::Vector3d::Zero();           // m
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();         // the tool's z axis (towards the surface)
  bool has_force = false;
  double force_n = 0.0;                                      // N pressing along the normal
};

struct Coverage {
  double area_m2 = 0.0;   // the area to treat
  size_t elements = 0;    // its elements
  // fractions of that area (by area, 0..1)
  double treated = 0.0;   // any treatment at all
  double within = 0.0, under = 0.0, over = 0.0;  // of band_quantity against the target band
  // the treated part alone: its area, and how it sits against the band (fractions of it, 0..1) —
  // the uniformity of what was done, where `within` above also counts what was not
  double treated_m2 = 0.0;
  double treated_within = 0.0, treated_under = 0.0, treated_over = 0.0;
};

class TreatmentMap {
 public:
  // Cuts `workpiece_W` (the workpiece's mesh in its own frame) into elements and indexes them
  // (allocates; not on a loop). Throws avt::ConfigError (source: "treatment") when the mesh is
  // empty or would make more than kMaxElements elements.
  TreatmentMap(const geometry::Mesh& workpiece_W, const TreatmentParams& params);
  static constexpr size_t kMaxElements = size_t{4} << 20;

  // One sample; returns how many elements it treated. Allocation-free. Samples must come in time
  // order; an older one is ignored.
  int Add(const ContactSample& sample);
  // Back to untreated (the elements and the area kept).
  void Clear();
  // The values (and the version) of `other`, a map of the same elements (the GUI's copy).
  void CopyValuesFrom(const TreatmentMap& other);

  const TreatmentParams& params() const { return params_; }
  size_t size() const { return area_.size(); }
  // Element e's corners are corners()[3e .. 3e+2] (W, counter-clockwise seen from outside).
  const std::vector<Eigen::Vector3f>& corners() const { return corners_; }
  const Eigen::Vector3f& centroid(size_t e) const { return centroid_[e]; }
  const Eigen::Vector3f& normal(size_t e) const { return normal_[e]; }
  float area(size_t e) const { return area_[e]; }
  bool in_area(size_t e) const { return in_area_[e] != 0; }
  bool has_area() const { return has_area_; }
  float dwell(size_t e) const { return dwell_[e]; }
  float force_time(size_t e) const { return force_time_[e]; }
  uint32_t passes(size_t e) const { return passes_[e]; }
  double Value(Quantity quantity, size_t e) const;
  double MaxValue(Quantity quantity) const;
  // -1 under the band, 0 within, +1 over (band_quantity).
  int BandOf(size_t e) const;

  Coverage ComputeCoverage() const;
  // Changes whenever Add treats something, Clear or a Load (readers compare it).
  uint64_t version() const { return version_; }
  uint64_t samples() const { return samples_; }        // Add calls
  uint64_t contact_samples() const { return contact_samples_; }
  // Of the workpiece mesh and the element size: a saved map fits only the workpiece it was made on.
  uint64_t fingerprint() const { return fingerprint_; }

  // The map as a file (docs/TREATMENT.md): the elements' corners, the area, the three quantities,
  // the parameters, a checksum. Written to FILE.tmp and renamed: a crash leaves the old file whole.
  // Throws avt::ConfigError naming the file.
  void Save(const std::filesystem::path& file) const;
  // A saved map alone (the report's: no cell needed). Throws avt::ConfigError naming the file and
  // what is wrong (not a map, cut short, a bad checksum, a non-finite or negative value, ...).
  static TreatmentMap LoadFile(const std::filesystem::path& file);
  // Continues a saved session on this map: the file must be of the same workpiece and elements.
  // Throws avt::ConfigError naming the file (and leaves this map as it was).
  void Load(const std::filesystem::path& file);

 private:
  TreatmentMap() = default;
  void Index();
  void MarkArea();
  void SetCorners(std::vector<Eigen::Vector3f> corners);

  TreatmentParams params_;
  std::vector<Eigen::Vector3f> corners_, centroid_, normal_;
  std::vector<float> area_;
  std::vector<uint8_t> in_area_;
  bool has_area_ = false;
  std::vector<float> dwell_, force_time_;
  std::vector<uint32_t> passes_;
  std::vector<double> last_t_;  // when the element was last under the pad (-inf: never)
  // a uniform grid over the centroids: cell c's elements are items_[start_[c] .. start_[c+1])
  Eigen::Vector3f grid_origin_ = Eigen::Vector3f::Zero();
  float grid_cell_ = 1.0f;
  std::array<int, 3> grid_dims_{1, 1, 1};
  std::vector<uint32_t> start_, items_;
  double last_sample_t_ = -1e300;
  uint64_t version_ = 1, samples_ = 0, contact_samples_ = 0, fingerprint_ = 0;
};

}  // namespace avt::treatment
