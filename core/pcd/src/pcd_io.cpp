#include "avt/pcd/pcd_io.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "avt/base/error.h"
#include "avt/base/input_file.h"

namespace avt::pcd {

namespace {

void Save(const std::filesystem::path& file, const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  if (pcl::io::savePCDFileBinaryCompressed(file.string(), cloud) != 0) {
    throw std::runtime_error(file.string() + ": cannot write the PCD file");
  }
}

// PCL's reader trusts the header (a garbage file crashed pcl::PCDReader::read in PCL 1.13 here):
// the header is checked first, every key PCD v0.7 requires, and the data's size against it.
void CheckHeader(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string(), "", "cannot open the PCD file");
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::streamoff data_at = -1;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    // a PCD header is text: a control byte in it (NUL included) is refused before PCL parses the
    // line (fuzz_pcd: a VERSION line with NULs in it made PCL's reader allocate a garbage size)
    for (const char c : line) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\t' && c != '\r') || u >= 0x7f) {
        throw ConfigError(file.string(), "", "the PCD header has a byte that is not text (" + std::to_string(u) +
                                                 ") in line " + std::to_string(n + 1));
      }
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> values;
    for (std::string v; words >> v;) values.push_back(v);
    static const char* kKeys[] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throw ConfigError(file.string(), "", "not a PCD file (line '" + line.substr(0, 40) + "' is not a PCD header key)");
    }
    header[key] = values;
    if (key == "DATA" && values.size() != 1) {
      throw ConfigError(file.string(), "DATA", "must be one word (ascii, binary or binary_compressed), not '" +
                                                   Excerpt(line, 40) + "'");
    }
    if (key == "DATA") {
      data_at = in.tellg();
      break;
    }
  }
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"}) {
    if (!header.count(key) || header[key].empty()) throw ConfigError(file.string(), key, "missing from the PCD header");
  }
  // PCL's reader (1.13) goes on reading header lines after DATA — it stops at the first line that
  // is not one, skipping empty lines and comments — and uses the last DATA it saw: a second header
  // there is what PCL would read, not the one checked here (fuzz_pcd: a binary file with a
  // binary_compressed header after its DATA line crashed PCL's reader). PCL compares prefixes.
  {
    static const char* kPclKeys[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT",
                                     "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    std::ifstream after(file, std::ios::binary);
    after.seekg(data_at);
    for (int n = 0; n < 64 && std::getline(after, line); ++n) {
      const size_t start = line.find_first_not_of(" \t\r");
      if (start == std::string::npos || line[start] == '#') continue;
      for (const char* key : kPclKeys) {
        if (line.compare(start, std::strlen(key), key) == 0) {
          throw ConfigError(file.string(), "DATA",
                            "a header line follows DATA ('" + Excerpt(line.substr(start), 24) +
                                "'): a second header, which PCL would read instead of the first");
        }
      }
      break;
    }
  }
  const size_t fields = header["FIELDS"].size();
  if (header["SIZE"].size() != fields || header["TYPE"].size() != fields ||
      (header.count("COUNT") && header["COUNT"].size() != fields)) {
    throw ConfigError(file.string(), "SIZE", "SIZE, TYPE and COUNT must have one entry per field");
  }
  // strictly decimal digits: std::stoull takes "-1" as 2^64 - 1, and WIDTH -1 x HEIGHT -1 wraps to 1
  auto number = [&](const std::string& key, const std::string& text) {
    if (text.empty() || text.size() > 10 || text.find_first_not_of("0123456789") != std::string::npos) {
      throw ConfigError(file.string(), key, "is not a non-negative whole number: '" + Excerpt(text, 20) + "'");
    }
    return std::stoull(text);
  };
  constexpr unsigned long long kMaxPoints = 100000000ull;
  const unsigned long long width = number("WIDTH", header["WIDTH"][0]), height = number("HEIGHT", header["HEIGHT"][0]);
  const unsigned long long points = number("POINTS", header["POINTS"][0]);
  if (width > kMaxPoints || height > kMaxPoints || width * height != points || points > kMaxPoints) {
    throw ConfigError(file.string(), "POINTS", "must be WIDTH x HEIGHT (and at most 1e8)");
  }
  // no points: nothing to use, and PCL's conversion of an empty cloud binds a reference to its
  // (null) first point (fuzz_pcd, UBSan)
  if (points == 0) throw ConfigError(file.string(), "POINTS", "is 0: a PCD file without points");
  unsigned long long point_bytes = 0;
  for (size_t i = 0; i < fields; ++i) {
    unsigned long long size = 0, count = 1;
    size = number("SIZE", header["SIZE"][i]);
    if (header.count("COUNT")) count = number("COUNT", header["COUNT"][i]);
    if (count == 0 || count > 4096) throw ConfigError(file.string(), "COUNT", "must be 1 to 4096 per field");
    if (size != 1 && size != 2 && size != 4 && size != 8) throw ConfigError(file.string(), "SIZE", "must be 1, 2, 4 or 8 bytes");
    const std::string& type = header["TYPE"][i];  // PCD v0.7: F (float: 4 or 8 bytes), I or U
    if (!(type == "I" || type == "U" || (type == "F" && (size == 4 || size == 8)))) {
      throw ConfigError(file.string(), "TYPE", "must be F (with SIZE 4 or 8), I or U, not '" + Excerpt(type, 8) + "'");
    }
    point_bytes += size * count;
  }
  if (point_bytes == 0 || point_bytes > (1ull << 20)) {
    throw ConfigError(file.string(), "SIZE", "a point of " + std::to_string(point_bytes) + " bytes (1 byte to 1 MiB)");
  }
  const std::string& data = header["DATA"][0];
  const auto file_size = static_cast<unsigned long long>(std::filesystem::file_size(file));
  if (data == "binary") {
    if (file_size < static_cast<unsigned long long>(data_at) + points * point_bytes) {
      throw ConfigError(file.string(), "DATA", "the file is shorter than its header says (truncated?)");
    }
  } else if (data == "binary_compressed") {
    // the block: compressed size, uncompressed size (little-endian uint32), then the LZF data
    if (file_size < static_cast<unsigned long long>(data_at) + 8) throw ConfigError(file.string(), "DATA", "no compressed data");
    in.clear();
    in.seekg(data_at);
    unsigned char sizes[8] = {};
    in.read(reinterpret_cast<char*>(sizes), 8);
    auto u32 = [&](int at) {
      return static_cast<unsigned long long>(sizes[at]) | static_cast<unsigned long long>(sizes[at + 1]) << 8 |
             static_cast<unsigned long long>(sizes[at + 2]) << 16 | static_cast<unsigned long long>(sizes[at + 3]) << 24;
    };
    const unsigned long long compressed = u32(0), uncompressed = u32(4);
    if (!in || compressed == 0 || uncompressed != points * point_bytes) {
      throw ConfigError(file.string(), "DATA", "the compressed block's sizes (" + std::to_string(compressed) + ", " +
                                                   std::to_string(uncompressed) + " bytes) do not match the header (" +
                                                   std::to_string(points * point_bytes) + " bytes of points)");
    }
    if (file_size < static_cast<unsigned long long>(data_at) + 8 + compressed) {
      throw ConfigError(file.string(), "DATA", "the file is shorter than its compressed block says (truncated?)");
    }
  } else if (data == "ascii") {
    // one point per line: the data must hold as many lines as the header claims points
    in.clear();
    in.seekg(data_at);
    // and each row exactly one number per value of the point: PCL's ASCII reader writes a row's
    // values where it expects them, past its buffer for a longer row (heap corruption, seen
    // under valgrind on a fuzz_pcd input)
    unsigned long long values_per_point = 0;
    for (size_t i = 0; i < fields; ++i) values_per_point += header.count("COUNT") ? number("COUNT", header["COUNT"][i]) : 1;
    unsigned long long lines = 0;
    for (std::string row; lines < points && std::getline(in, row);) {
      if (row.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream words(row);
      unsigned long long values = 0;
      for (std::string word; words >> word; ++values) {
        char* end = nullptr;
        std::strtod(word.c_str(), &end);
        if (end == word.c_str() || *end != '\0') {
          throw ConfigError(file.string(), "DATA", "row " + std::to_string(lines + 1) + " has '" + Excerpt(word, 20) +
                                                       "', not a number");
        }
      }
      if (values != values_per_point) {
        throw ConfigError(file.string(), "DATA", "row " + std::to_string(lines + 1) + " has " + std::to_string(values) +
                                                     " values, a point " + std::to_string(values_per_point));
      }
      ++lines;
    }
    if (lines < points) {
      throw ConfigError(file.string(), "POINTS", "the header claims " + std::to_string(points) + " points, the data holds " +
                                                     std::to_string(lines));
    }
  } else {
    throw ConfigError(file.string(), "DATA", "must be ascii, binary or binary_compressed");
  }
}

pcl::PointCloud<pcl::PointXYZ> Load(const std::filesystem::path& file) {
  CheckInputFile(file, kPcdInput);
  CheckHeader(file);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (reader.read(file.string(), blob, origin, orientation, version) != 0) {
    throw ConfigError(file.string(), "", "not a readable PCD file");
  }
  bool x = false, y = false, z = false;
  for (const auto& f : blob.fields) {
    x = x || f.name == "x";
    y = y || f.name == "y";
    z = z || f.name == "z";
  }
  if (!(x && y && z)) throw ConfigError(file.string(), "FIELDS", "has no x, y, z");
  // what PCL read must hold what it claims: ASCII rows it could not parse leave the data short of
  // WIDTH x HEIGHT points, and its conversion copies past the end (a heap overflow found by
  // tests/fuzz/fuzz_pcd)
  const unsigned long long need = static_cast<unsigned long long>(blob.row_step) * blob.height;
  bool fields_fit = blob.point_step > 0 && static_cast<unsigned long long>(blob.point_step) * blob.width <= blob.row_step;
  for (const auto& f : blob.fields) {
    fields_fit = fields_fit && static_cast<unsigned long long>(f.offset) + static_cast<unsigned long long>(pcl::getFieldSize(f.datatype)) *
                                                                                std::max<unsigned>(f.count, 1u) <= blob.point_step;
  }
  if (!fields_fit || blob.data.size() < need) {
    throw ConfigError(file.string(), "DATA", "holds " + std::to_string(blob.data.size()) + " bytes of points, the header " +
                                                 std::to_string(need) + " (rows that are not numbers?)");
  }
  pcl::fromPCLPointCloud2(blob, cloud);
  cloud.sensor_origin_ = origin;
  cloud.sensor_orientation_ = orientation;
  return cloud;
}

}  // namespace

void WriteDepthFrame(const std::filesystem::path& file, const float* depth, const vision::CameraIntrinsics& k,
                     const Eigen::Isometry3d& X_BC) {
  pcl::PointCloud<pcl::PointXYZ> cloud(static_cast<uint32_t>(k.width), static_cast<uint32_t>(k.height));
  cloud.is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const float z = depth[static_cast<size_t>(v) * k.width + u];
      pcl::PointXYZ& p = cloud.at(u, v);
      if (!(z > 0.0f) || !std::isfinite(z)) {
        p.x = p.y = p.z = nan;
        continue;
      }
      p.x = static_cast<float>((u - k.cx) * z / k.fx);
      p.y = static_cast<float>((v - k.cy) * z / k.fy);
      p.z = z;
    }
  }
  const Eigen::Vector3d t = X_BC.translation();
  cloud.sensor_origin_ = Eigen::Vector4f(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z()), 0.0f);
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::Quaterniond(X_BC.linear()).cast<float>());
  Save(file, cloud);
}

DepthFrameFile ReadDepthFrame(const std::filesystem::path& file) {
  const pcl::PointCloud<pcl::PointXYZ> cloud = Load(file);
  if (cloud.height <= 1) throw ConfigError(file.string(), "HEIGHT", "is not an organized cloud (a depth frame has one point per pixel)");
  DepthFrameFile out;
  out.width = static_cast<int>(cloud.width);
  out.height = static_cast<int>(cloud.height);
  out.depth.resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const float z = cloud[i].z;
    out.depth[i] = std::isfinite(z) && z > 0.0f ? z : 0.0f;
  }
  const Eigen::Vector4f& o = cloud.sensor_origin_;
  const Eigen::Quaternionf& q = cloud.sensor_orientation_;
  if (!o.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0f) > 1e-3f) {
    throw ConfigError(file.string(), "VIEWPOINT", "is not a finite pose with a unit quaternion");
  }
  out.X_BC = Eigen::Isometry3d::Identity();
  out.X_BC.linear() = q.cast<double>().normalized().toRotationMatrix();
  out.X_BC.translation() = o.head<3>().cast<double>();
  return out;
}

void WriteCloud(const std::filesystem::path& file, const std::vector<Eigen::Vector3d>& points_B) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.reserve(points_B.size());
  for (const auto& p : points_B) {
    cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  Save(file, cloud);
}

std::vector<Eigen::Vector3d> ReadCloud(const std::filesystem::path& file) {
  const pcl::PointCloud<pcl::PointXYZ> cloud = Load(file);
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

}  // namespace avt::pcd
