#include "pcl_peers.h"

#include "../src/surface_samples.h"

#include <chrono>

#ifdef AVT_HAVE_PCL
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#endif

namespace avt::bench {

#ifndef AVT_HAVE_PCL

bool HavePcl() { return false; }
std::vector<PeerResult> PclPeers(const std::vector<Eigen::Vector3d>&, const geometry::Mesh&, const Eigen::Isometry3d&,
                                 double) {
  return {};
}

#else

bool HavePcl() { return true; }

namespace {

pcl::PointCloud<pcl::PointNormal>::Ptr SampleModel(const geometry::Mesh& mesh, const Eigen::Isometry3d& X, double spacing) {
  std::vector<Eigen::Vector3d> points, normals;
  SampleSurface(mesh, X, spacing, &points, &normals);
  auto out = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  for (size_t i = 0; i < points.size(); ++i) {
    pcl::PointNormal q;
    q.x = static_cast<float>(points[i].x());
    q.y = static_cast<float>(points[i].y());
    q.z = static_cast<float>(points[i].z());
    q.normal_x = static_cast<float>(normals[i].x());
    q.normal_y = static_cast<float>(normals[i].y());
    q.normal_z = static_cast<float>(normals[i].z());
    out->push_back(q);
  }
  return out;
}

template <typename Icp, typename Cloud>
PeerResult Run(const char* name, Icp& icp, const typename Cloud::Ptr& source, const typename Cloud::Ptr& target,
               const Eigen::Isometry3d& X_BW_nominal, double setup_ms) {
  PeerResult r;
  r.name = name;
  r.source_points = source->size();
  r.target_points = target->size();
  icp.setInputSource(source);
  icp.setInputTarget(target);
  // the same reach as ours: misplacements up to 3 cm and 5 deg, a 5 cm correspondence gate
  icp.setMaxCorrespondenceDistance(0.05);
  icp.setMaximumIterations(100);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-10);
  Cloud aligned;
  const auto t0 = std::chrono::steady_clock::now();
  icp.align(aligned);
  r.ms = setup_ms + std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.converged = icp.hasConverged();
  // T moves the scene onto the model at its nominal pose: the real pose is T^-1 X_nominal
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = icp.getFinalTransformation().template cast<double>();
  r.X_BW = T.inverse() * X_BW_nominal;
  return r;
}

}  // namespace

std::vector<PeerResult> PclPeers(const std::vector<Eigen::Vector3d>& cloud_B, const geometry::Mesh& model,
                                 const Eigen::Isometry3d& X_BW_nominal, double spacing) {
  std::vector<PeerResult> out;
  const auto target = SampleModel(model, X_BW_nominal, spacing);
  // point-to-point: the scene as plain points
  {
    auto source = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : cloud_B) source->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    auto target_xyz = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& q : *target) target_xyz->push_back(pcl::PointXYZ(q.x, q.y, q.z));
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    out.push_back(Run<decltype(icp), pcl::PointCloud<pcl::PointXYZ>>("PCL ICP (point-to-point)", icp, source, target_xyz,
                                                                     X_BW_nominal, 0.0));
  }
  // point-to-plane: the scene's normals estimated from 20 neighbours (timed with it)
  {
    const auto t0 = std::chrono::steady_clock::now();
    auto source = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
    auto xyz = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : cloud_B) xyz->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
    estimation.setInputCloud(xyz);
    estimation.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
    estimation.setKSearch(20);
    estimation.setViewPoint(0.5f, 0.0f, 1.5f);  // above the door, where the cameras are
    pcl::PointCloud<pcl::Normal> normals;
    estimation.compute(normals);
    for (size_t i = 0; i < xyz->size(); ++i) {
      pcl::PointNormal q;
      q.x = (*xyz)[i].x;
      q.y = (*xyz)[i].y;
      q.z = (*xyz)[i].z;
      q.normal_x = normals[i].normal_x;
      q.normal_y = normals[i].normal_y;
      q.normal_z = normals[i].normal_z;
      if (std::isfinite(q.normal_x)) source->push_back(q);
    }
    const double setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    // the model is a thin sheet sampled on both faces: match either face (with the default, PCL
    // keeps only pairs whose normals agree in sign)
    icp.setEnforceSameDirectionNormals(false);
    out.push_back(Run<decltype(icp), pcl::PointCloud<pcl::PointNormal>>("PCL point-to-plane ICP", icp, source, target,
                                                                        X_BW_nominal, setup_ms));
  }
  return out;
}

#endif

}  // namespace avt::bench
