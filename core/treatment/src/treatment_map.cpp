#include "avt/treatment/treatment_map.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "avt/base/error.h"
#include "avt/base/input_file.h"

namespace avt::treatment {

static_assert(std::endian::native == std::endian::little, "the map file is little-endian, as the host must be");

namespace {

struct QuantityText {
  const char *name, *label, *unit;
};
// by Quantity
constexpr QuantityText kQuantityText[kQuantities] = {
    {"force_time", "force x time", "N s"}, {"dwell", "dwell", "s"}, {"passes", "passes", ""}};

const QuantityText& TextOf(Quantity q) {
  const int i = static_cast<int>(q);
  static constexpr QuantityText kUnknown{"?", "?", ""};
  return i >= 0 && i < kQuantities ? kQuantityText[i] : kUnknown;
}

}  // namespace

const char* QuantityName(Quantity q) { return TextOf(q).name; }
const char* QuantityLabel(Quantity q) { return TextOf(q).label; }
const char* QuantityUnit(Quantity q) { return TextOf(q).unit; }

bool ParseQuantity(std::string_view name, Quantity* q) {
  for (int i = 0; i < kQuantities; ++i) {
    if (name == QuantityName(static_cast<Quantity>(i))) {
      *q = static_cast<Quantity>(i);
      return true;
    }
  }
  return false;
}

void ValidateParams(const TreatmentParams& p, const std::string& source) {
  auto in = [&](const char* field, double v, double lo, double hi, const char* unit) {
    if (!(std::isfinite(v) && v >= lo && v <= hi)) {
      char reason[160];
      std::snprintf(reason, sizeof reason, "is %g: must be in [%g, %g]%s%s", v, lo, hi, *unit ? " " : "", unit);
      throw ConfigError(source, std::string("treatment.") + field, reason);
    }
  };
  in("pad_diameter", p.pad_diameter, 0.001, 1.0, "m");
  in("contact_force", p.contact_force, 0.0, 1000.0, "N");
  in("reach", p.reach, 0.0005, 0.1, "m");
  in("element_size", p.element_size, 0.0005, 1.0, "m");
  in("pass_gap", p.pass_gap, 0.0, 60.0, "s");
  in("max_step", p.max_step, 0.001, 10.0, "s");
  in("target", p.target, 1e-9, 1e9, QuantityUnit(p.band_quantity));
  in("band", p.band, 0.0, 1.0, "");
  in("area_depth", p.area_depth, 0.0, 1.0, "m");
  if (!p.area_W.empty() && p.area_W.size() < 3) {
    throw ConfigError(source, "treatment.area", "a polygon needs at least 3 points (it has " +
                                                    std::to_string(p.area_W.size()) + ")");
  }
  for (const auto& v : p.area_W) {
    if (!v.allFinite()) throw ConfigError(source, "treatment.area", "has a non-finite coordinate");
  }
}

namespace {

constexpr float kMaxCoordinate = 1.0e4f;  // m: a workpiece's coordinates are metres, not kilometres

// FNV-1a, 64 bits: the file's checksum and the workpiece's fingerprint.
uint64_t Fnv(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* b = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= 1099511628211ull;
  }
  return h;
}

// Cuts each triangle into n^2 (n = ceil(longest edge / size)) with the winding outward: the
// vertex normals, where the mesh has them, say which side is out.
std::vector<Eigen::Vector3f> Subdivide(const geometry::Mesh& mesh, double size) {
  size_t total = 0;
  std::vector<int> splits(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (uint32_t i : tri) {
      if (i >= mesh.positions.size()) {
        throw ConfigError("treatment", "workpiece", "triangle " + std::to_string(t) + " names vertex " +
                                                        std::to_string(i) + " of " + std::to_string(mesh.positions.size()));
      }
    }
    const Eigen::Vector3f& a = mesh.positions[tri[0]];
    const Eigen::Vector3f& b = mesh.positions[tri[1]];
    const Eigen::Vector3f& c = mesh.positions[tri[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const float far = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
    if (!std::isfinite(longest) || !(far <= kMaxCoordinate)) {
      throw ConfigError("treatment", "workpiece", "triangle " + std::to_string(t) + " is not finite or beyond 10 km");
    }
    const double n = std::max(1.0, std::ceil(longest / size - 1e-9));
    if (n * n + static_cast<double>(total) > static_cast<double>(TreatmentMap::kMaxElements)) {
      throw ConfigError("treatment", "treatment.element_size",
                        "the workpiece would need more than " + std::to_string(TreatmentMap::kMaxElements) +
                            " elements at " + std::to_string(size) + " m: choose a larger element_size");
    }
    splits[t] = static_cast<int>(n);
    total += static_cast<size_t>(n * n);
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(3 * total);
  const bool normals = mesh.normals.size() == mesh.positions.size();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    Eigen::Vector3f a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
    if (normals) {
      const Eigen::Vector3f nv = mesh.normals[tri[0]] + mesh.normals[tri[1]] + mesh.normals[tri[2]];
      if ((b - a).cross(c - a).dot(nv) < 0.0f) std::swap(b, c);
    }
    const int n = splits[t];
    const Eigen::Vector3f du = (b - a) / static_cast<float>(n), dv = (c - a) / static_cast<float>(n);
    auto at = [&](int i, int j) { return Eigen::Vector3f(a + du * static_cast<float>(i) + dv * static_cast<float>(j)); };
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i + j < n; ++i) {
        out.insert(out.end(), {at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j + 1 < n) out.insert(out.end(), {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
  }
  return out;
}

}  // namespace

uint64_t MapChecksum(const void* data, size_t size) { return Fnv(data, size); }

TreatmentMap::TreatmentMap(const geometry::Mesh& mesh, const TreatmentParams& params) : params_(params) {
  ValidateParams(params, "treatment");
  if (mesh.triangles.empty()) throw ConfigError("treatment", "workpiece", "the workpiece mesh has no triangles");
  uint64_t h = Fnv(mesh.positions.data(), mesh.positions.size() * sizeof(Eigen::Vector3f));
  h = Fnv(mesh.triangles.data(), mesh.triangles.size() * sizeof(mesh.triangles[0]), h);
  h = Fnv(&params.element_size, sizeof params.element_size, h);
  fingerprint_ = h;
  SetCorners(Subdivide(mesh, params.element_size));
  MarkArea();
  Index();
}

void TreatmentMap::SetCorners(std::vector<Eigen::Vector3f> corners) {
  corners_ = std::move(corners);
  const size_t n = corners_.size() / 3;
  centroid_.resize(n);
  normal_.resize(n);
  area_.resize(n);
  for (size_t e = 0; e < n; ++e) {
    const Eigen::Vector3f& a = corners_[3 * e];
    const Eigen::Vector3f& b = corners_[3 * e + 1];
    const Eigen::Vector3f& c = corners_[3 * e + 2];
    centroid_[e] = (a + b + c) / 3.0f;
    const Eigen::Vector3f cross = (b - a).cross(c - a);
    const float twice = cross.norm();
    area_[e] = 0.5f * twice;
    normal_[e] = twice > 0.0f ? Eigen::Vector3f(cross / twice) : Eigen::Vector3f::Zero();
  }
  in_area_.assign(n, 1);
  dwell_.assign(n, 0.0f);
  force_time_.assign(n, 0.0f);
  passes_.assign(n, 0);
  last_t_.assign(n, -std::numeric_limits<double>::infinity());
}

void TreatmentMap::MarkArea() {
  has_area_ = !params_.area_W.empty();
  if (!has_area_) return;
  const auto& poly = params_.area_W;
  // the polygon's plane: Newell's normal through the mean point
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& p = poly[i];
    const Eigen::Vector3d& q = poly[(i + 1) % poly.size()];
    normal += Eigen::Vector3d((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()),
                              (p.x() - q.x()) * (p.y() + q.y()));
    mean += p;
  }
  mean /= static_cast<double>(poly.size());
  if (normal.norm() < 1e-12) throw ConfigError("treatment", "treatment.area", "the polygon encloses no area (its points are on a line)");
  normal.normalize();
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  std::vector<Eigen::Vector2d> flat;
  for (const auto& p : poly) flat.emplace_back((p - mean).dot(u), (p - mean).dot(v));
  for (size_t e = 0; e < size(); ++e) {
    const Eigen::Vector3d c = centroid_[e].cast<double>() - mean;
    bool inside = std::abs(c.dot(normal)) <= params_.area_depth && std::abs(normal_[e].cast<double>().dot(normal)) > 0.5;
    if (inside) {  // even-odd rule
      const double x = c.dot(u), y = c.dot(v);
      bool odd = false;
      for (size_t i = 0, j = flat.size() - 1; i < flat.size(); j = i++) {
        if ((flat[i].y() > y) != (flat[j].y() > y) &&
            x < (flat[j].x() - flat[i].x()) * (y - flat[i].y()) / (flat[j].y() - flat[i].y()) + flat[i].x()) {
          odd = !odd;
        }
      }
      inside = odd;
    }
    in_area_[e] = inside ? 1 : 0;
  }
}

void TreatmentMap::Index() {
  Eigen::AlignedBox3f box;
  for (const auto& c : centroid_) box.extend(c);
  grid_origin_ = box.min();
  const Eigen::Vector3f extent = box.max() - box.min();
  grid_cell_ = std::max(static_cast<float>(0.5 * params_.pad_diameter), 1e-4f);
  for (;;) {  // at most ~4 M cells: a grid cell grows for a huge workpiece (counted in double: no overflow)
    double cells = 1.0;
    for (int i = 0; i < 3; ++i) cells *= std::floor(static_cast<double>(extent[i]) / grid_cell_) + 1.0;
    if (cells <= 4.0e6) break;
    grid_cell_ *= 2.0f;
  }
  for (int i = 0; i < 3; ++i) grid_dims_[static_cast<size_t>(i)] = static_cast<int>(extent[i] / grid_cell_) + 1;
  const size_t cells = static_cast<size_t>(grid_dims_[0]) * grid_dims_[1] * grid_dims_[2];
  auto cell_of = [&](const Eigen::Vector3f& c) {
    size_t index = 0;
    for (int i = 2; i >= 0; --i) {
      const int k = std::clamp(static_cast<int>((c[i] - grid_origin_[i]) / grid_cell_), 0, grid_dims_[static_cast<size_t>(i)] - 1);
      index = index * static_cast<size_t>(grid_dims_[static_cast<size_t>(i)]) + static_cast<size_t>(k);
    }
    return index;
  };
  start_.assign(cells + 1, 0);
  for (const auto& c : centroid_) ++start_[cell_of(c) + 1];
  for (size_t i = 0; i < cells; ++i) start_[i + 1] += start_[i];
  items_.resize(centroid_.size());
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t e = 0; e < centroid_.size(); ++e) items_[fill[cell_of(centroid_[e])]++] = static_cast<uint32_t>(e);
}

int TreatmentMap::Add(const ContactSample& s) {
  if (!(s.t > last_sample_t_)) return 0;  // NaN or not newer
  const double dt = samples_ == 0 ? 0.0 : std::min(s.t - last_sample_t_, params_.max_step);
  last_sample_t_ = s.t;
  ++samples_;
  if (!s.has_force || !(s.force_n >= params_.contact_force) || !std::isfinite(s.force_n)) return 0;
  if (!s.tcp_B.allFinite() || !s.axis_B.allFinite() || !s.X_BW.matrix().allFinite()) return 0;
  const double axis_norm = s.axis_B.norm();
  if (!(axis_norm > 1e-9)) return 0;
  ++contact_samples_;
  const Eigen::Isometry3d X_WB = s.X_BW.inverse();
  const Eigen::Vector3f p = (X_WB * s.tcp_B).cast<float>();
  const Eigen::Vector3f a = (X_WB.linear() * (s.axis_B / axis_norm)).cast<float>();
  const float r = static_cast<float>(0.5 * params_.pad_diameter), reach = static_cast<float>(params_.reach);
  const float r2 = r * r, margin = r + reach;
  std::array<int, 3> lo{}, hi{};
  for (int i = 0; i < 3; ++i) {
    const size_t k = static_cast<size_t>(i);
    // clamped before the cast: a tool anywhere (a bad pose, 1e30 m away) is only out of the grid
    const double top = static_cast<double>(grid_dims_[k]);
    const double first = std::clamp(std::floor((static_cast<double>(p[i]) - margin - grid_origin_[i]) / grid_cell_), -1.0, top);
    const double last = std::clamp(std::floor((static_cast<double>(p[i]) + margin - grid_origin_[i]) / grid_cell_), -1.0, top);
    lo[k] = std::max(static_cast<int>(first), 0);
    hi[k] = std::min(static_cast<int>(last), grid_dims_[k] - 1);
    if (lo[k] > hi[k]) return 0;  // the pad is nowhere near the workpiece
  }
  const float fdt = static_cast<float>(dt), fft = static_cast<float>(s.force_n * dt);
  int treated = 0;
  for (int z = lo[2]; z <= hi[2]; ++z) {
    for (int y = lo[1]; y <= hi[1]; ++y) {
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const size_t cell = (static_cast<size_t>(z) * static_cast<size_t>(grid_dims_[1]) + static_cast<size_t>(y)) *
                                static_cast<size_t>(grid_dims_[0]) + static_cast<size_t>(x);
        for (uint32_t i = start_[cell]; i < start_[cell + 1]; ++i) {
          const uint32_t e = items_[i];
          const Eigen::Vector3f v = centroid_[e] - p;
          const float along = v.dot(a);
          if (along > reach || along < -reach) continue;
          if (v.squaredNorm() - along * along > r2) continue;
          if (normal_[e].dot(a) > -0.5f) continue;  // not facing the tool
          if (s.t - last_t_[e] > params_.pass_gap) ++passes_[e];
          last_t_[e] = s.t;
          dwell_[e] += fdt;
          force_time_[e] += fft;
          ++treated;
        }
      }
    }
  }
  if (treated > 0) ++version_;
  return treated;
}

void TreatmentMap::Clear() {
  std::fill(dwell_.begin(), dwell_.end(), 0.0f);
  std::fill(force_time_.begin(), force_time_.end(), 0.0f);
  std::fill(passes_.begin(), passes_.end(), 0u);
  std::fill(last_t_.begin(), last_t_.end(), -std::numeric_limits<double>::infinity());
  last_sample_t_ = -1e300;
  samples_ = contact_samples_ = 0;
  ++version_;
}

void TreatmentMap::CopyValuesFrom(const TreatmentMap& other) {
  if (other.size() != size()) throw std::invalid_argument("TreatmentMap::CopyValuesFrom: another workpiece's map");
  dwell_ = other.dwell_;
  force_time_ = other.force_time_;
  passes_ = other.passes_;
  last_t_ = other.last_t_;
  last_sample_t_ = other.last_sample_t_;
  samples_ = other.samples_;
  contact_samples_ = other.contact_samples_;
  version_ = other.version_;
}

double TreatmentMap::Value(Quantity q, size_t e) const {
  switch (q) {
    case Quantity::kForceTime: return force_time_[e];
    case Quantity::kDwell: return dwell_[e];
    case Quantity::kPasses: return passes_[e];
  }
  return 0.0;
}

double TreatmentMap::MaxValue(Quantity q) const {
  double m = 0.0;
  for (size_t e = 0; e < size(); ++e) m = std::max(m, Value(q, e));
  return m;
}

int TreatmentMap::BandOf(size_t e) const {
  const double v = Value(params_.band_quantity, e);
  if (v < params_.target * (1.0 - params_.band)) return -1;
  if (v > params_.target * (1.0 + params_.band)) return 1;
  return 0;
}

Coverage TreatmentMap::ComputeCoverage() const {
  Coverage c;
  double treated = 0.0, within = 0.0, under = 0.0, over = 0.0, t_within = 0.0, t_under = 0.0, t_over = 0.0;
  for (size_t e = 0; e < size(); ++e) {
    if (!in_area_[e]) continue;
    const double a = area_[e];
    c.area_m2 += a;
    ++c.elements;
    const int band = BandOf(e);
    (band < 0 ? under : band > 0 ? over : within) += a;
    if (dwell_[e] > 0.0f) {
      treated += a;
      (band < 0 ? t_under : band > 0 ? t_over : t_within) += a;
    }
  }
  if (c.area_m2 > 0.0) {
    c.treated = treated / c.area_m2;
    c.within = within / c.area_m2;
    c.under = under / c.area_m2;
    c.over = over / c.area_m2;
  }
  c.treated_m2 = treated;
  if (treated > 0.0) {
    c.treated_within = t_within / treated;
    c.treated_under = t_under / treated;
    c.treated_over = t_over / treated;
  }
  return c;
}

// ---- the file ----

namespace {

constexpr char kMagic[8] = {'A', 'V', 'T', 'T', 'M', 'A', 'P', '\n'};
constexpr uint32_t kFormat = 1;
constexpr InputKind kMapInput{"a treatment map", uint64_t{512} << 20};
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 9 * 8 + 1 + 8 + 8 + 8 + 8;
constexpr size_t kElementBytes = 9 * 4 + 1 + 4 + 4 + 4;

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
void PutArray(std::string* out, const std::vector<T>& v) {
  out->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

struct Reader {
  const std::string& bytes;
  size_t at = 0;
  template <typename T>
  T Get() {
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  template <typename T>
  void GetArray(std::vector<T>* v, size_t n) {
    v->resize(n);
    std::memcpy(static_cast<void*>(v->data()), bytes.data() + at, n * sizeof(T));
    at += n * sizeof(T);
  }
};

}  // namespace

void TreatmentMap::Save(const std::filesystem::path& file) const {
  std::string out;
  out.reserve(kHeaderBytes + size() * kElementBytes + 8);
  out.append(kMagic, sizeof kMagic);
  Put(&out, kFormat);
  Put(&out, static_cast<uint32_t>(params_.band_quantity));
  for (double v : {params_.pad_diameter, params_.contact_force, params_.reach, params_.element_size, params_.pass_gap,
                   params_.max_step, params_.target, params_.band, params_.area_depth}) {
    Put(&out, v);
  }
  Put(&out, static_cast<uint8_t>(has_area_ ? 1 : 0));
  Put(&out, fingerprint_);
  Put(&out, static_cast<uint64_t>(size()));
  Put(&out, samples_);
  Put(&out, contact_samples_);
  PutArray(&out, corners_);
  PutArray(&out, in_area_);
  PutArray(&out, dwell_);
  PutArray(&out, force_time_);
  PutArray(&out, passes_);
  Put(&out, Fnv(out.data(), out.size()));

  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(out.data(), static_cast<std::streamsize>(out.size()));
    f.flush();
    if (!f) throw ConfigError(file.string(), "", std::string("cannot write the treatment map: ") + std::strerror(errno));
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw ConfigError(file.string(), "", "cannot write the treatment map: " + ec.message());
}

TreatmentMap TreatmentMap::LoadFile(const std::filesystem::path& file) {
  const std::string bytes = ReadInputFile(file, kMapInput);
  const std::string name = file.string();
  auto fail = [&](const std::string& why) -> void { throw ConfigError(name, "", "not a usable treatment map: " + why); };
  if (bytes.size() < kHeaderBytes + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    fail("it does not start with avteleop's treatment-map header");
  }
  Reader r{bytes, sizeof kMagic};
  const uint32_t format = r.Get<uint32_t>();
  if (format != kFormat) fail("format " + std::to_string(format) + ", this build reads " + std::to_string(kFormat));
  TreatmentMap map;
  const uint32_t quantity = r.Get<uint32_t>();
  if (quantity >= static_cast<uint32_t>(kQuantities)) fail("unknown band quantity " + std::to_string(quantity));
  TreatmentParams& p = map.params_;
  p.band_quantity = static_cast<Quantity>(quantity);
  for (double* v : {&p.pad_diameter, &p.contact_force, &p.reach, &p.element_size, &p.pass_gap, &p.max_step, &p.target,
                    &p.band, &p.area_depth}) {
    *v = r.Get<double>();
  }
  try {
    ValidateParams(p, name);
  } catch (const ConfigError& e) {
    fail("its parameters: " + e.field() + " " + e.reason());
  }
  map.has_area_ = r.Get<uint8_t>() != 0;
  map.fingerprint_ = r.Get<uint64_t>();
  const uint64_t n = r.Get<uint64_t>();
  map.samples_ = r.Get<uint64_t>();
  map.contact_samples_ = r.Get<uint64_t>();
  if (n == 0 || n > kMaxElements) fail(std::to_string(n) + " elements (1 to " + std::to_string(kMaxElements) + ")");
  const uint64_t expected = kHeaderBytes + n * kElementBytes + 8;
  if (bytes.size() != expected) {
    fail(std::to_string(bytes.size()) + " bytes where " + std::to_string(n) + " elements make " + std::to_string(expected) +
         (bytes.size() < expected ? " (cut short)" : ""));
  }
  uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
  if (sum != Fnv(bytes.data(), bytes.size() - 8)) fail("its checksum does not match (the file was changed or damaged)");
  std::vector<Eigen::Vector3f> corners;
  r.GetArray(&corners, 3 * n);
  for (const auto& c : corners) {  // a workpiece is metres, not kilometres
    if (!c.allFinite() || c.cwiseAbs().maxCoeff() > kMaxCoordinate) fail("an element's corner is not finite or beyond 10 km");
  }
  map.SetCorners(std::move(corners));
  r.GetArray(&map.in_area_, n);
  r.GetArray(&map.dwell_, n);
  r.GetArray(&map.force_time_, n);
  r.GetArray(&map.passes_, n);
  for (size_t e = 0; e < n; ++e) {
    if (!(map.dwell_[e] >= 0.0f && std::isfinite(map.dwell_[e]) && map.force_time_[e] >= 0.0f &&
          std::isfinite(map.force_time_[e]))) {
      fail("element " + std::to_string(e) + " has a negative or non-finite value");
    }
    if (map.in_area_[e] > 1) fail("element " + std::to_string(e) + "'s area flag is " + std::to_string(map.in_area_[e]));
  }
  map.Index();
  return map;
}

void TreatmentMap::Load(const std::filesystem::path& file) {
  TreatmentMap saved = LoadFile(file);
  if (saved.fingerprint_ != fingerprint_ || saved.size() != size()) {
    throw ConfigError(file.string(), "",
                      "this treatment map was made on another workpiece mesh or element size (" + std::to_string(saved.size()) +
                          " elements, this workpiece has " + std::to_string(size()) + ")");
  }
  dwell_ = std::move(saved.dwell_);
  force_time_ = std::move(saved.force_time_);
  passes_ = std::move(saved.passes_);
  std::fill(last_t_.begin(), last_t_.end(), -std::numeric_limits<double>::infinity());
  ++version_;
}

}  // namespace avt::treatment
