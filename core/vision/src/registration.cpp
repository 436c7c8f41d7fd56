#include "avt/vision/registration.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

#include <Eigen/Eigenvalues>

#include "avt/vision/cloud.h"

namespace avt::vision {

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

Eigen::Isometry3d Exp(const Vector6& xi) {  // [omega; v], small motions: rotation by angle-axis
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  if (angle > 1e-12) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  T.translation() = xi.tail<3>();
  return T;
}

struct Accumulator {
  Matrix6 H = Matrix6::Zero();
  Vector6 g = Vector6::Zero();
  double r2 = 0.0;
  size_t inliers = 0, edge = 0, silhouette = 0;
  void Add(const Vector6& J, double r, double w) {
    H += w * J * J.transpose();
    g += w * J * r;
  }
};

uint64_t CellKey(const Eigen::Vector3d& p, double cell) {
  const int64_t ix = FloorToInt(p.x() / cell), iy = FloorToInt(p.y() / cell), iz = FloorToInt(p.z() / cell);
  return (static_cast<uint64_t>(ix & 0x1FFFFF) << 42) | (static_cast<uint64_t>(iy & 0x1FFFFF) << 21) |
         static_cast<uint64_t>(iz & 0x1FFFFF);
}

Eigen::Vector3d ClosestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return a + t * d;
}

}  // namespace

WorkpieceRegistration::WorkpieceRegistration(const geometry::Mesh& model, const RegistrationParams& params)
    : params_(params), surface_(model), bounds_(model.Bounds().cast<double>()) {
  length_ = std::max(0.1, 0.5 * bounds_.sizes().norm());
  // The boundary: edges of one triangle only, vertices welded by position first (a mesh loaded from
  // STL has every triangle's own copies)
  std::map<std::array<int64_t, 3>, uint32_t> weld;
  std::vector<uint32_t> id(model.positions.size());
  for (size_t i = 0; i < model.positions.size(); ++i) {
    const Eigen::Vector3f& v = model.positions[i];
    const std::array<int64_t, 3> key = {std::llround(v.x() * 1e6), std::llround(v.y() * 1e6), std::llround(v.z() * 1e6)};
    id[i] = weld.emplace(key, static_cast<uint32_t>(i)).first->second;
  }
  struct EdgeUse {
    int count = 0;
    uint32_t a = 0, b = 0, opposite = 0;
  };
  std::map<std::pair<uint32_t, uint32_t>, EdgeUse> edges;
  for (const auto& t : model.triangles) {
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = id[t[e]], b = id[t[(e + 1) % 3]], c = id[t[(e + 2) % 3]];
      if (a == b) continue;
      EdgeUse& use = edges[{std::min(a, b), std::max(a, b)}];
      ++use.count;
      use.a = a;
      use.b = b;
      use.opposite = c;
    }
  }
  auto at = [&](uint32_t i) { return model.positions[i].cast<double>(); };
  for (const auto& [key, use] : edges) {
    if (use.count != 1) continue;
    const Eigen::Vector3d a = at(use.a), b = at(use.b), c = at(use.opposite);
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    Eigen::Vector3d out = (b - a).cross(normal);
    if (out.norm() < 1e-15) continue;
    out.normalize();
    if (out.dot(c - a) > 0.0) out = -out;
    segments_.push_back({a, b, out});
  }
  // each segment listed in every cell within one cell of it: a point's own cell lists every
  // segment closer than a cell
  cell_ = 2.0 * params_.initial_scale;
  for (size_t i = 0; i < segments_.size(); ++i) {
    Eigen::AlignedBox3d box;
    box.extend(segments_[i].a);
    box.extend(segments_[i].b);
    const Eigen::Array3d lo = (box.min().array() / cell_).floor() - 1.0, hi = (box.max().array() / cell_).floor() + 1.0;
    for (double x = lo.x(); x <= hi.x(); ++x)
      for (double y = lo.y(); y <= hi.y(); ++y)
        for (double z = lo.z(); z <= hi.z(); ++z)
          grid_[CellKey(Eigen::Vector3d((x + 0.5) * cell_, (y + 0.5) * cell_, (z + 0.5) * cell_), cell_)].push_back(
              static_cast<int32_t>(i));
  }
}

int32_t WorkpieceRegistration::NearestSegment(const Eigen::Vector3d& p, Eigen::Vector3d* closest) const {
  const auto found = grid_.find(CellKey(p, cell_));
  if (found == grid_.end()) return -1;
  int32_t best = -1;
  double best_d2 = cell_ * cell_;
  for (const int32_t i : found->second) {
    const Eigen::Vector3d c = ClosestOnSegment(p, segments_[i].a, segments_[i].b);
    const double d2 = (p - c).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
      *closest = c;
    }
  }
  return best;
}

void WorkpieceRegistration::ScanRows(const DepthView& v, const Eigen::Isometry3d& X_WB, const Eigen::AlignedBox3d& box,
                                     int y0, int y1, bool with_points, Band* band) const {
  const Eigen::Isometry3d X_WC = X_WB * v.X_BC;
  const Eigen::Matrix3d R = X_WC.linear();
  const Eigen::Vector3d eye = X_WC.translation();
  const int w = v.k.width, h = v.k.height;
  const int stride = std::max(1, params_.pixel_stride);
  const double ifx = 1.0 / v.k.fx, ify = 1.0 / v.k.fy;
  auto valid = [](float z) { return z > 0.0f && std::isfinite(z); };
  // the pixel's ray in the model frame, R ((x - cx) / fx, (y - cy) / fy, 1), is linear in x
  const Eigen::Vector3d ray_dx = R.col(0) * ifx;
  for (int y = y0; y < y1; ++y) {
    const float* row = v.depth + static_cast<size_t>(y) * w;
    const Eigen::Vector3d row_ray = R * Eigen::Vector3d(-v.k.cx * ifx, (y - v.k.cy) * ify, 1.0);
    for (int x = 0; x < w; ++x) {
      const float z = row[x];
      if (!valid(z)) continue;
      const Eigen::Vector3d p = eye + static_cast<double>(z) * (row_ray + static_cast<double>(x) * ray_dx);
      if (!box.contains(p)) continue;
      if (with_points && y % stride == 0 && x % stride == 0) band->points.push_back(p);
      // Silhouette candidates, along each image axis from this pixel: the first valid pixel within
      // kMaxGap + 1 that is deeper by the jump than this one and than the surface continued at
      // its slope (the background), or none at all (nothing within range). Depth cameras leave a
      // band of invalid pixels at a depth edge (the simulated Kinect one on each side, where the
      // local normal is lost): the edge lies between this pixel and the first one beyond the
      // band. The ICP keeps the pairs whose background lies behind the model's surface plane.
      static constexpr int kDx[4] = {1, -1, 0, 0}, kDy[4] = {0, 0, 1, -1};
      constexpr int kMaxGap = 3;
      auto inside = [&](int px, int py) { return px >= 0 && py >= 0 && px < w && py < h; };
      auto depth_at = [&](int px, int py) { return v.depth[static_cast<size_t>(py) * w + px]; };
      const float jump = static_cast<float>(params_.silhouette_jump);
      for (int j = 0; j < 4; ++j) {
        if (!inside(x + kDx[j], y + kDy[j])) continue;
        const float z1 = depth_at(x + kDx[j], y + kDy[j]);
        if (valid(z1) && z1 < z + jump) continue;  // the common case: the surface goes on
        int step = 1;
        while (step <= kMaxGap + 1 && inside(x + step * kDx[j], y + step * kDy[j]) &&
               !valid(depth_at(x + step * kDx[j], y + step * kDy[j])))
          ++step;
        const int bx = x + step * kDx[j], by = y + step * kDy[j];
        double range_b = std::numeric_limits<double>::infinity();
        int ray_step = step;
        if (step > kMaxGap + 1) {
          ray_step = 1;  // no return beyond: the edge is next to this pixel
        } else {
          if (!inside(bx, by)) continue;  // the image's border, not an edge
          const float zb = depth_at(bx, by);
          const int px = x - kDx[j], py = y - kDy[j];
          const float zp = inside(px, py) ? depth_at(px, py) : 0.0f;
          if (zb < z + jump || (valid(zp) && zb < z + static_cast<float>(step) * (z - zp) + jump)) continue;
          range_b = Eigen::Vector3d((bx - v.k.cx) * ifx, (by - v.k.cy) * ify, 1.0).norm() * zb;
        }
        // the ray the edge is measured against: midway along the image axis to the background
        // pixel, expressed as that pixel's ray; the ICP takes the midpoint with this pixel's
        const Eigen::Vector3d ray_b =
            R * Eigen::Vector3d((x + ray_step * kDx[j] - v.k.cx) * ifx, (y + ray_step * kDy[j] - v.k.cy) * ify, 1.0);
        band->pairs.push_back({p, eye, ray_b / ray_b.norm(), range_b});
      }
    }
  }
}

void WorkpieceRegistration::Prepare(const std::vector<DepthView>& views, const Eigen::Isometry3d& X_BW, bool with_points) {
  // crop to the model's bounds in its own frame, widened by the misplacement expected
  Eigen::AlignedBox3d box = bounds_;
  box.min() -= Eigen::Vector3d::Constant(params_.max_offset);
  box.max() += Eigen::Vector3d::Constant(params_.max_offset);
  const Eigen::Isometry3d X_WB = X_BW.inverse();
  // Bands of kBandRows rows of every view, band b on thread b % threads, each into its own lists,
  // joined in band order: the same points and pairs in the same order as one thread's scan
  constexpr int kBandRows = 32;
  struct Job {
    const DepthView* view;
    int y0, y1;
  };
  std::vector<Job> jobs;
  for (const DepthView& v : views) {
    if (v.depth == nullptr) continue;
    for (int y = 0; y < v.k.height; y += kBandRows) jobs.push_back({&v, y, std::min(v.k.height, y + kBandRows)});
  }
  if (bands_.size() < jobs.size()) bands_.resize(jobs.size());
  const int threads = std::max(1, std::min(params_.threads, static_cast<int>(jobs.size())));
  auto work = [&](int k) {
    for (size_t j = static_cast<size_t>(k); j < jobs.size(); j += static_cast<size_t>(threads)) {
      bands_[j].points.clear();
      bands_[j].pairs.clear();
      ScanRows(*jobs[j].view, X_WB, box, jobs[j].y0, jobs[j].y1, with_points, &bands_[j]);
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& t : pool) t.join();
  cropped_.clear();
  pairs_.clear();
  for (size_t j = 0; j < jobs.size(); ++j) {
    cropped_.insert(cropped_.end(), bands_[j].points.begin(), bands_[j].points.end());
    pairs_.insert(pairs_.end(), bands_[j].pairs.begin(), bands_[j].pairs.end());
  }
  points_ = VoxelDownsample(cropped_, params_.voxel);
  if (points_.size() > params_.max_points) {
    const size_t every = (points_.size() + params_.max_points - 1) / params_.max_points;
    size_t kept = 0;
    for (size_t i = 0; i < points_.size(); i += every) points_[kept++] = points_[i];
    points_.resize(kept);
  }
}

bool WorkpieceRegistration::Silhouette(const SilhouettePair& s, const Eigen::Isometry3d& T, double surface_gate,
                                       double gate, bool reuse, int32_t* hint, Eigen::Vector3d* m,
                                       Eigen::Vector3d* outward, double* r) const {
  const Eigen::Vector3d q = T * s.point;
  const geometry::ClosestPoint c = reuse ? surface_.OnTriangle(q, *hint) : surface_.QueryBelow(q, surface_gate, *hint);
  if (c.triangle < 0 || c.distance > surface_gate) return false;  // this pixel does not see the workpiece
  *hint = c.triangle;
  // both rays onto the surface's plane at the workpiece pixel: the edge lies between them
  const Eigen::Vector3d eye = T * s.eye, ray_a = q - eye, ray_b = T.linear() * s.ray;
  const Eigen::Vector3d& n = c.normal;
  const double den_a = n.dot(ray_a), den_b = n.dot(ray_b);
  if (std::abs(den_a) < 0.2 * ray_a.norm() || std::abs(den_b) < 0.2) return false;  // grazing
  const double h = n.dot(c.point - eye);
  if (s.range - h / den_b < params_.silhouette_jump) return false;  // the neighbour sees the surface, not behind it
  *m = eye + 0.5 * (ray_a * (h / den_a) + ray_b * (h / den_b));
  Eigen::Vector3d on_edge;
  const int32_t seg = NearestSegment(*m, &on_edge);
  if (seg < 0) return false;
  *outward = segments_[static_cast<size_t>(seg)].outward;
  *r = (*m - on_edge).dot(*outward);  // > 0: the real edge is beyond the model's
  return std::abs(*r) <= gate;
}

EdgeFit WorkpieceRegistration::CheckEdges(const std::vector<DepthView>& views, const Eigen::Isometry3d& X_BW) {
  Prepare(views, X_BW, false);
  EdgeFit fit;
  fit.candidates = pairs_.size();
  pair_hints_.assign(pairs_.size(), -1);
  // the pairs whose workpiece pixel lies on the model's surface (the fine stage's gate), their
  // edge residual as far as the boundary grid reaches
  struct Residual {
    Eigen::Vector3d o;
    double r;
  };
  std::vector<Residual> residuals;
  residuals.reserve(pairs_.size());
  for (size_t i = 0; i < pairs_.size(); ++i) {
    Eigen::Vector3d m, o;
    double r;
    if (Silhouette(pairs_[i], Eigen::Isometry3d::Identity(), 2.0 * params_.final_scale, cell_, false, &pair_hints_[i], &m,
                   &o, &r))
      residuals.push_back({o, r});
  }
  fit.pairs = residuals.size();
  if (fit.pairs < 20) return fit;
  // the in-plane shift that best explains them (translation only; Cauchy weights annealed from
  // 2 cm to the fine stage's scale over a few reweighted rounds): the noise averages out over
  // thousands of pairs, a slide of the whole part does not, and pairs that are not the workpiece's
  // edge (a robot link's silhouette over it) weigh little. Only in the directions the edges
  // constrain: their outward directions span the part's plane; its normal is the surface points'.
  Eigen::Matrix3d span = Eigen::Matrix3d::Zero();
  for (const Residual& e : residuals) span += e.o * e.o.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> directions(span);
  Eigen::Matrix<double, 3, Eigen::Dynamic> basis(3, 0);
  for (int k = 0; k < 3; ++k) {
    if (directions.eigenvalues()[k] < 0.05 * directions.eigenvalues().maxCoeff()) continue;
    basis.conservativeResize(3, basis.cols() + 1);
    basis.col(basis.cols() - 1) = directions.eigenvectors().col(k);
  }
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  double scale = 0.02;
  for (int round = 0; round < 12; ++round) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const Residual& e : residuals) {
      const double left = e.r - e.o.dot(shift);
      const double w = 1.0 / (1.0 + (left / scale) * (left / scale));
      A += w * e.o * e.o.transpose();
      b += w * e.o * e.r;
    }
    const Eigen::MatrixXd Ab = basis.transpose() * A * basis;
    const Eigen::VectorXd bb = basis.transpose() * b;
    const Eigen::Vector3d next = basis * Ab.ldlt().solve(bb);  // how far the real edges lie beyond the model's
    const bool done = (next - shift).norm() < 1e-5 && scale <= params_.final_scale;
    shift = next;
    if (done) break;
    scale = std::max(params_.final_scale, 0.5 * scale);
  }
  fit.shift_m = shift.norm();
  fit.shift_B = X_BW.linear() * shift;
  return fit;
}

std::vector<Eigen::Vector3d> WorkpieceRegistration::PointsInB() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points_.size());
  for (const auto& p : points_) out.push_back(X_BW_start_ * p);
  return out;
}

RegistrationResult WorkpieceRegistration::Register(const std::vector<DepthView>& views, const Eigen::Isometry3d& X_BW_start) {
  const RegistrationParams& p = params_;
  X_BW_start_ = X_BW_start;
  RegistrationResult result;
  result.X_BW = X_BW_start;
  const auto t0 = std::chrono::steady_clock::now();
  Prepare(views, X_BW_start, true);
  result.prepare_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.points_used = points_.size();
  result.silhouette_pairs = pairs_.size();
  if (points_.size() < 50) return result;

  // T maps the points (in the start model frame) onto the model: the estimate of X_WB_actual * X_BW_start
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const int threads = std::max(1, p.threads);
  hints_.assign(points_.size(), -1);
  pair_hints_.assign(pairs_.size(), -1);
  // The silhouette gives the in-plane position; without it (no background seen beyond any edge)
  // points beyond the model's boundary are pulled point-to-point onto it instead: the real part
  // reaches further than the model is placed (biased by the noise: only the points pushed outward
  // pull, docs/VISION.md)
  const bool silhouette = pairs_.size() >= 20;
  // Points far from the surface (the arm, the table, clutter) are the most expensive to query and
  // contribute nothing: each keeps the distance of its last query and the path length `moved` had
  // then; a point cannot have come closer than that distance minus what the estimate moved since
  // (a bound on how far any point moved), so while that stays beyond the gate it is not queried.
  last_distance_.assign(points_.size(), 0.0f);
  moved_at_.assign(points_.size(), 0.0f);
  double reach = 0.0;  // the farthest point from the model frame's origin: a rotation's lever
  for (const auto& x : points_) reach = std::max(reach, x.norm());
  double moved = 0.0;
  double scale = p.initial_scale;
  size_t edge_points = 0;
  Matrix6 last_H = Matrix6::Zero();
  std::vector<Accumulator> acc(static_cast<size_t>(threads));
  // Fine iterations reuse a point's (or pair's) triangle while the estimate moved less than
  // kReuse since its last search (one exact point-to-triangle test instead of a search): where
  // the nearest triangle did change, that iteration's correspondence is a neighbour's plane, off
  // by the surface's curvature over a millimetre. Every point is searched again in the first
  // fine iteration and in the one after a small step, and only such a full iteration converges:
  // the result is the fixed point of the exact correspondences.
  constexpr double kReuse = 0.001;  // m
  bool full = true;
  pair_moved_at_.assign(pairs_.size(), 0.0f);
  for (int it = 0; it < p.max_iterations; ++it) {
    std::fill(acc.begin(), acc.end(), Accumulator{});
    // coarse to fine: while the kernel is wide, a tenth of the points (in a fixed pattern) is
    // enough. Registration bench (docs/BENCHMARKS.md): a fifth and a tenth end at the same errors
    // in all eight cases (within 2 um), a tenth 10-30 % sooner in the wide ones; a twentieth
    // loses one wide case (35 mm off).
    constexpr size_t kCoarseEvery = 10;
    const bool coarse = scale > 2.0 * p.final_scale;
    const size_t step = static_cast<size_t>(threads) * (coarse ? kCoarseEvery : 1);
    const double gate = 2.0 * scale;
    // the silhouette once the surface points have the estimate within millimetres: its test that
    // the neighbour lies behind the surface needs the surface's plane where it really is
    const bool fine_silhouette = silhouette && !coarse;
    auto cauchy = [scale](double d) { return 1.0 / (1.0 + (d / scale) * (d / scale)); };
    // a correspondence last searched when the estimate had moved `searched_at`
    auto reusable = [&](int32_t hint, float searched_at) { return !full && hint >= 0 && moved - searched_at < kReuse; };
    auto work = [&](int k) {
      Accumulator& a = acc[static_cast<size_t>(k)];
      for (size_t i = static_cast<size_t>(k); i < points_.size(); i += step) {
        if (last_distance_[i] - (moved - moved_at_[i]) > gate) continue;  // still beyond the gate
        const Eigen::Vector3d q = T * points_[i];
        geometry::ClosestPoint c;
        if (reusable(hints_[i], moved_at_[i])) {
          c = surface_.OnTriangle(q, hints_[i]);
        } else {
          // only a surface within the gate is of use: the search prunes beyond it
          c = surface_.QueryBelow(q, gate, hints_[i]);
          last_distance_[i] = static_cast<float>(c.distance);
          moved_at_[i] = static_cast<float>(moved);
          if (c.triangle < 0) continue;  // at least `gate` away
          hints_[i] = c.triangle;
        }
        if (c.distance > gate) continue;  // not the workpiece (or not yet)
        const Eigen::Vector3d& n = c.normal;
        const Eigen::Vector3d e = q - c.point;
        const double r = e.dot(n);
        const double tangential = (e - r * n).norm();
        const double w = cauchy(c.distance);
        if (tangential < 2e-4 + 0.05 * c.distance) {
          // over the surface: point-to-plane
          Vector6 J;
          J.head<3>() = q.cross(n) / length_;  // rotation scaled by the model's size: balanced units
          J.tail<3>() = n;
          a.Add(J, r, w);
          a.r2 += r * r;
          ++a.inliers;
          continue;
        }
        ++a.edge;  // beyond the model's boundary
        if (fine_silhouette) continue;
        for (int axis = 0; axis < 3; ++axis) {
          const Eigen::Vector3d u = Eigen::Vector3d::Unit(axis);
          Vector6 J;
          J.head<3>() = q.cross(u) / length_;
          J.tail<3>() = u;
          a.Add(J, e[axis], w);
        }
      }
      if (!fine_silhouette) return;
      for (size_t i = static_cast<size_t>(k); i < pairs_.size(); i += static_cast<size_t>(threads)) {
        Eigen::Vector3d m, o;
        double r;
        const bool reuse = reusable(pair_hints_[i], pair_moved_at_[i]);
        if (!reuse) pair_moved_at_[i] = static_cast<float>(moved);
        if (!Silhouette(pairs_[i], T, gate, gate, reuse, &pair_hints_[i], &m, &o, &r)) continue;
        Vector6 J;
        J.head<3>() = m.cross(o) / length_;
        J.tail<3>() = o;
        a.Add(J, r, cauchy(r));
        ++a.silhouette;
      }
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
    work(0);
    for (auto& t : pool) t.join();
    Accumulator total;
    for (const auto& a : acc) {
      total.H += a.H;
      total.g += a.g;
      total.r2 += a.r2;
      total.inliers += a.inliers;
      total.edge += a.edge;
      total.silhouette += a.silhouette;
    }
    result.iterations = it + 1;
    if (total.inliers < 20) break;
    last_H = total.H;
    // Levenberg-Marquardt damping, and steps bounded (1 cm, 1 deg) so that one poorly constrained
    // iteration cannot throw the estimate away
    Matrix6 A = total.H;
    A.diagonal() *= 1.0 + 1e-3;
    A.diagonal().array() += 1e-9 * std::max(1.0, total.H.diagonal().maxCoeff());
    Vector6 xi = -A.ldlt().solve(total.g);
    xi.head<3>() /= length_;
    const double rot = xi.head<3>().norm(), trans = xi.tail<3>().norm();
    const double limit = std::max(rot / (M_PI / 180.0), trans / 0.01);
    if (limit > 1.0) xi /= limit;
    T = Exp(xi) * T;
    // no point moved farther than the step's translation plus its rotation times the lever (with
    // margin for the step's coupling and float rounding)
    moved += 1.01 * (xi.tail<3>().norm() + xi.head<3>().norm() * (reach + T.translation().norm())) + 1e-6;
    result.inliers = total.inliers;
    result.silhouette_inliers = total.silhouette;
    edge_points = total.edge;
    result.rms_residual = std::sqrt(total.r2 / static_cast<double>(total.inliers));
    const bool small = xi.head<3>().norm() < 4e-5 && xi.tail<3>().norm() < 2e-5;  // 20 um, 0.0023 deg
    if (!coarse && full && scale <= p.final_scale * 1.0001 && small) {
      result.converged = true;
      break;
    }
    // the kernel narrows once a step moves the points less than its scale: while the estimate still
    // travels (steps at their bound, the part centimetres and degrees away) the wide kernel keeps
    // the distant correspondences that pull it in
    const double motion = xi.tail<3>().norm() + xi.head<3>().norm() * reach;
    if (motion < scale) scale = std::max(p.final_scale, 0.8 * scale);
    full = coarse || small;
  }
  // the points, moved by T, lie on the model placed at X_BW_start: the real model pose is X_BW_start T^-1
  result.X_BW = X_BW_start * T.inverse();
  result.inlier_fraction = static_cast<double>(result.inliers + edge_points) / static_cast<double>(points_.size());
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(last_H);
  const double largest = eig.eigenvalues().maxCoeff();
  result.conditioning = largest > 0.0 ? eig.eigenvalues().minCoeff() / largest : 0.0;
  result.confidence = std::clamp(result.inlier_fraction, 0.0, 1.0) * std::clamp(result.conditioning / 0.01, 0.0, 1.0) *
                      (result.converged ? 1.0 : 0.5);
  result.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace avt::vision
