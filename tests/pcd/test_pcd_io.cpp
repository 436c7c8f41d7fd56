// avt::pcd: depth frames and clouds through PCL's PCD I/O and back, exactly; bad files name the file.
#include <cmath>
#include <fstream>
#include <random>

#include <doctest/doctest.h>

#include "avt/base/error.h"
#include "avt/pcd/pcd_io.h"
#include "avt/vision/cloud.h"
#include "test_support.h"

using namespace avt;

TEST_CASE("a depth frame goes to an organized PCD with its camera pose, and comes back exactly") {
  const vision::CameraIntrinsics k = vision::KinectV2();
  std::vector<float> depth(static_cast<size_t>(k.width) * k.height);
  std::mt19937 rng(avt::test::Seed() + 4);  // 5 at the default seed
  std::uniform_real_distribution<float> z(0.5f, 4.0f);
  size_t invalid = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    depth[i] = i % 7 == 0 ? 0.0f : (i % 11 == 0 ? std::nanf("") : z(rng));
    invalid += !(depth[i] > 0.0f);
  }
  const Eigen::Isometry3d X_BC = vision::LookAt(Eigen::Vector3d(1.6, 0.9, 1.3), Eigen::Vector3d(0.45, 0.0, 0.35));
  const auto file = test::ScratchDir("pcd_io") / "frame.pcd";
  pcd::WriteDepthFrame(file, depth.data(), k, X_BC);
  const pcd::DepthFrameFile back = pcd::ReadDepthFrame(file);
  CHECK(back.width == k.width);
  CHECK(back.height == k.height);
  size_t differ = 0, zeros = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    const float expected = depth[i] > 0.0f ? depth[i] : 0.0f;
    differ += back.depth[i] != expected;
    zeros += back.depth[i] == 0.0f;
  }
  CHECK(differ == 0);
  CHECK(zeros == invalid);
  CHECK((back.X_BC.translation() - X_BC.translation()).norm() < 1e-6);
  // PCD writes the VIEWPOINT in single precision: the rotation comes back within ~2e-6 rad
  CHECK(Eigen::AngleAxisd(back.X_BC.linear().transpose() * X_BC.linear()).angle() < 1e-5);
  MESSAGE(depth.size() << " pixels, " << std::filesystem::file_size(file) << " bytes on disk (binary compressed)");
}

TEST_CASE("an unorganized cloud round-trips; bad files are errors that name them") {
  std::vector<Eigen::Vector3d> cloud = {{0.1, 0.2, 0.3}, {-1.0, 2.0, 0.5}, {0.0, 0.0, 1e-3}};
  const auto dir = test::ScratchDir("pcd_io_bad");
  pcd::WriteCloud(dir / "cloud.pcd", cloud);
  const auto back = pcd::ReadCloud(dir / "cloud.pcd");
  REQUIRE(back.size() == cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) CHECK((back[i] - cloud[i]).norm() < 1e-6);
  // an unorganized cloud is not a depth frame
  CHECK_THROWS_WITH_AS(pcd::ReadDepthFrame(dir / "cloud.pcd"), doctest::Contains("not an organized cloud"), ConfigError);
  // garbage, and a missing file
  std::ofstream(dir / "garbage.pcd") << "this is not a point cloud\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "garbage.pcd"), doctest::Contains("garbage.pcd"), ConfigError);
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "missing.pcd"), doctest::Contains("missing.pcd"), ConfigError);
  // a truncated recording (a binary PCD cut short) and a header that does not add up
  {
    std::ofstream f(dir / "truncated.pcd", std::ios::binary);
    f << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
         "POINTS 100\nDATA binary\n";
    const float some[6] = {1, 2, 3, 4, 5, 6};
    f.write(reinterpret_cast<const char*>(some), sizeof some);
  }
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "truncated.pcd"), doctest::Contains("shorter than its header"), ConfigError);
  std::ofstream(dir / "inconsistent.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 2\nPOINTS 7\nDATA ascii\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "inconsistent.pcd"), doctest::Contains("POINTS"), ConfigError);
}

TEST_CASE("PCD files that reached PCL's reader past the old header check now stop at the check") {
  const auto dir = test::ScratchDir("pcd_io_hostile");
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  // compressed data whose block claims sizes of 0 (PCL: SIGSEGV)
  {
    std::ofstream f(dir / "compressed_zero.pcd", std::ios::binary);
    f << head << "WIDTH 10\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\nDATA binary_compressed\n";
    const char zeros[64] = {};
    f.write(zeros, sizeof zeros);
  }
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "compressed_zero.pcd"), doctest::Contains("compressed block"), ConfigError);
  // WIDTH -1 HEIGHT -1: the size check wrapped to 1 point (PCL: heap overflow)
  std::ofstream(dir / "negative.pcd") << head << "WIDTH -1\nHEIGHT -1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "negative.pcd"), doctest::Contains("WIDTH"), ConfigError);
  // more points claimed than the data holds (PCL: heap overflow under ASan)
  std::ofstream(dir / "short_ascii.pcd") << head << "WIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5\nDATA ascii\n1 2 3\n4 5 6\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "short_ascii.pcd"), doctest::Contains("the data holds 2"), ConfigError);
  // a row PCL cannot parse as numbers (it would leave the cloud short)
  std::ofstream(dir / "bad_row.pcd") << head << "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\nfoo 5 6\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "bad_row.pcd"), doctest::Contains("row 2 has 'foo', not a number"), ConfigError);
  // a device is not a PCD file
  CHECK_THROWS_WITH_AS(pcd::ReadCloud("/dev/zero"), doctest::Contains("character device"), ConfigError);
}

TEST_CASE("a PCD whose ASCII rows PCL cannot parse is refused before PCL's conversion copies past its data (a fuzz finding)") {
  // tests/fuzz/fuzz_pcd found it: header lines after DATA read as rows; PCL's ASCII reader then wrote
  // past its buffer (valgrind) and its conversion read past it (ASan)
  const auto file = test::TestDataDir() / "pcd/data/pcl_ascii_short_data.pcd";
  // (now refused one step earlier: its header lines after DATA are a second header, below)
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(file), doctest::Contains("a header line follows DATA ('SIZE"), ConfigError);
}

TEST_CASE("a PCD with a second header after its DATA line is refused before PCL reads that one (a fuzz finding)") {
  // tests/fuzz/fuzz_pcd found it: DATA binary, then a whole binary_compressed header; PCL's reader
  // goes on reading header lines after DATA, took the second one and copied from a null block
  // (the file itself is now refused one step earlier: its DATA line has more than one word)
  const auto file = test::TestDataDir() / "pcd/data/pcl_second_header_after_data.pcd";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(file), doctest::Contains("must be one word"), ConfigError);
  // a clean DATA line and then a second header
  const auto dir = test::ScratchDir("pcd_second_header");
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\n"
                             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\n";
  std::ofstream(dir / "second.pcd") << header << "DATA binary\n" << header << "DATA binary_compressed\n"
                                    << std::string(200, '\0');
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "second.pcd"), doctest::Contains("a header line follows DATA"), ConfigError);
}

TEST_CASE("a PCD header with bytes that are not text is refused before PCL parses it (a fuzz finding)") {
  // tests/fuzz/fuzz_pcd found it: a VERSION line with NUL and control bytes, and a DATA line with
  // more words than its one; PCL's reader then asked for a 106 TB allocation (ASan)
  const auto file = test::TestDataDir() / "pcd/data/pcl_header_with_nul_bytes.pcd";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(file), doctest::Contains("a byte that is not text"), ConfigError);
  const auto dir = test::ScratchDir("pcd_data_words");
  std::ofstream(dir / "two_words.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                                          "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii extra\n1 2 3\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "two_words.pcd"), doctest::Contains("must be one word"), ConfigError);
}

TEST_CASE("a PCD without points, or with a TYPE PCD does not have, is refused (a fuzz finding)") {
  // tests/fuzz/fuzz_pcd found it: POINTS 0 and TYPE 1: PCL's conversion bound a reference to the
  // empty cloud's first point (UBSan)
  const auto file = test::TestDataDir() / "pcd/data/pcl_no_points_bad_type.pcd";
  CHECK_THROWS_AS(pcd::ReadCloud(file), ConfigError);
  const auto dir = test::ScratchDir("pcd_points_type");
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n";
  std::ofstream(dir / "empty.pcd") << head << "TYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "empty.pcd"), doctest::Contains("without points"), ConfigError);
  std::ofstream(dir / "type.pcd") << head << "TYPE F 1 F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  CHECK_THROWS_WITH_AS(pcd::ReadCloud(dir / "type.pcd"), doctest::Contains("must be F (with SIZE 4 or 8), I or U"), ConfigError);
}
