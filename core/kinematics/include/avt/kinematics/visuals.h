// What a robot looks like: the <visual> meshes of its URDF, each tied to the frame of the chain
// it moves with, for the renderer.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "avt/kinematics/chain.h"

namespace avt::kinematics {

struct LinkVisual {
  std::string link;
  std::filesystem::path mesh;  // resolved against the URDF's folder
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  std::array<float, 4> rgba{0.7f, 0.7f, 0.7f, 1.0f};  // the material's colour (grey without one)
  // The visual moves with the child frame of moving joint `anchor` of the chain (-1: the base
  // frame B); X_AV is the visual's pose in that frame (fixed joints and the visual's origin).
  int anchor = -1;
  Eigen::Isometry3d X_AV = Eigen::Isometry3d::Identity();
};

// Where `package://NAME/rest` URIs point, as ROS resolves them: first the named folders (a cell's
// `[packages]` table), then each folder of the search path (ROS_PACKAGE_PATH's, colon-separated):
// the folder itself when it is package NAME, else the first folder below it (3 levels at most,
// in name order) that is — "is package NAME": it holds a package.xml whose <name> is NAME, or it
// is named NAME and holds a package.xml.
struct PackagePaths {
  std::vector<std::pair<std::string, std::filesystem::path>> named;
  std::vector<std::filesystem::path> search;
  // The named folders plus ROS_PACKAGE_PATH's (when set).
  static PackagePaths WithEnvironment(std::vector<std::pair<std::string, std::filesystem::path>> named);
};

// A URDF's mesh URI as a file: `package://NAME/rest` through `packages`, `file:///abs`, an
// absolute path, or a path relative to the URDF's folder. Throws avt::ConfigError (file: the URDF,
// key: `where`) naming the package and every place searched when a package is not found.
std::filesystem::path ResolveMeshUri(const std::string& uri, const std::filesystem::path& urdf,
                                     const PackagePaths& packages, const std::string& where);

// The mesh visuals of every link rigidly attached to `chain`'s base or to one of its moving links
// (links on branches off the chain are drawn at their joints' zero). Other geometry types (box,
// cylinder, sphere) are not drawn yet. Throws avt::ConfigError naming the file for a URDF that does
// not parse or a visual whose mesh does not exist (or whose package is not found).
std::vector<LinkVisual> LoadVisuals(const std::filesystem::path& urdf, const Chain& chain,
                                    const PackagePaths& packages = PackagePaths::WithEnvironment({}));

// The pose in B of each visual at joint values q.
void VisualPoses(const Chain& chain, const std::vector<LinkVisual>& visuals, const JointVector& q,
                 std::vector<Eigen::Isometry3d>* X_BV);

}  // namespace avt::kinematics
