// The guard in front of every reader of outside input.
#include <doctest/doctest.h>

#include <chrono>
#include <fstream>
#include <sys/stat.h>

#include "avt/base/error.h"
#include "avt/base/input_file.h"
#include "test_support.h"

using avt::ConfigError;

TEST_CASE("input files: devices, folders, FIFOs, NULs and oversize files are refused at once, by name") {
  const auto dir = avt::test::ScratchDir("input_file");
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH_AS(avt::ReadInputFile("/dev/zero", avt::kConfigInput, "cell"),
                       doctest::Contains("found a character device"), ConfigError);
  CHECK_THROWS_WITH_AS(avt::ReadInputFile("/dev/urandom", avt::kUrdfInput, "robot.urdf"),
                       doctest::Contains("robot.urdf"), ConfigError);
  CHECK_THROWS_WITH_AS(avt::ReadInputFile(dir, avt::kConfigInput), doctest::Contains("found a folder"), ConfigError);
  REQUIRE(mkfifo((dir / "fifo").c_str(), 0600) == 0);
  CHECK_THROWS_WITH_AS(avt::ReadInputFile(dir / "fifo", avt::kConfigInput), doctest::Contains("found a FIFO"), ConfigError);
  CHECK_THROWS_WITH_AS(avt::ReadInputFile(dir / "missing.toml", avt::kConfigInput), doctest::Contains("does not exist"),
                       ConfigError);
  const std::string with_nul("a\0b.toml", 8);
  CHECK_THROWS_WITH_AS(avt::ReadInputFile(std::filesystem::path(with_nul), avt::kConfigInput),
                       doctest::Contains("NUL character"), ConfigError);
  {  // a sparse file of 5 MiB: over the configuration cap
    std::ofstream big(dir / "big.toml", std::ios::binary);
    big.seekp((5 << 20) - 1);
    big.put('\n');
  }
  CHECK_THROWS_WITH_AS(avt::ReadInputFile(dir / "big.toml", avt::kConfigInput), doctest::Contains("more than the 4 MiB"),
                       ConfigError);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(1));
  std::ofstream(dir / "ok.toml") << "a = 1\n";
  CHECK(avt::ReadInputFile(dir / "ok.toml", avt::kConfigInput) == "a = 1\n");
}

TEST_CASE("excerpts of values are short and printable") {
  const std::string big(5 << 20, 'x');
  const std::string e = avt::Excerpt(big);
  CHECK(e.size() < 100);
  CHECK(e.find("5242880 bytes") != std::string::npos);
  CHECK(avt::Excerpt(std::string("a\nb\x01", 4)) == "a?b?");
}

TEST_CASE("an error that echoes a 5 MB value stays short") {
  const std::string value(5 << 20, 'v');
  const avt::ConfigError e("cell.toml", "plugins.robot.plugin", "no plugin with id '" + value + "'", 3);
  CHECK(std::string(e.what()).size() < 2500);
  CHECK(std::string(e.what()).find("cell.toml:3: plugins.robot.plugin: no plugin with id 'vvv") != std::string::npos);
  CHECK(e.reason().size() > value.size());  // the whole reason is still there for a program to read
}
