// Golden-image checks (after Magnum's image tests): compare a render with a PNG kept in the source
// tree under stated tolerances; on failure write the actual image and an amplified diff next to
// the test's scratch files and say where. Set AVT_UPDATE_GOLDENS=1 to write the goldens instead
// (then look at every changed PNG before committing it: docs/RENDERING.md).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <doctest/doctest.h>

#include "avt/render/image.h"
#include "test_support.h"

namespace avt::test {

// Every golden states its tolerance and why (what may legitimately move in that image).
struct GoldenTolerance {
  int pixel = 2;             // a channel may differ by this much (0..255) without counting
  double max_fraction = 0.002;  // at most this fraction of pixels may differ by more
  double mean = 0.5;         // and the mean channel difference stays under this
  const char* why = nullptr; // required: the reason for these numbers
};

inline void CheckGolden(const render::Image& actual, const std::filesystem::path& golden,
                        const GoldenTolerance& tolerance) {
  REQUIRE_MESSAGE(tolerance.why != nullptr, golden.string() << ": a golden states why its tolerance is what it is");
  const char* update = std::getenv("AVT_UPDATE_GOLDENS");
  if (update && std::string(update) == "1") {
    render::WritePng(actual, golden);
    MESSAGE("golden written: " << golden.string());
    return;
  }
  REQUIRE_MESSAGE(std::filesystem::exists(golden),
                  "no golden " << golden.string() << " (run the test with AVT_UPDATE_GOLDENS=1 and look at it)");
  const render::Image expected = render::ReadPng(golden);
  const render::ImageDifference d = render::Compare(actual, expected, tolerance.pixel);
  const double fraction = d.same_size ? static_cast<double>(d.pixels_over) / (actual.width * actual.height) : 1.0;
  const bool ok = d.same_size && fraction <= tolerance.max_fraction && d.mean <= tolerance.mean;
  if (!ok) {
    const auto dir = BinaryDir() / "test-output/golden";
    const auto stem = golden.stem().string();
    render::WritePng(actual, dir / (stem + ".actual.png"));
    if (d.same_size) render::WritePng(render::Difference(actual, expected), dir / (stem + ".diff.png"));
    FAIL_CHECK("render differs from " << golden.string() << ": " << (d.same_size ? "" : "size differs; ")
                                      << d.pixels_over << " pixels over " << tolerance.pixel << " ("
                                      << fraction * 100 << " %, allowed " << tolerance.max_fraction * 100
                                      << " %), mean " << d.mean << " (allowed " << tolerance.mean << "), max "
                                      << d.max << "; actual and diff in " << dir.string());
  } else {
    MESSAGE(golden.filename().string() << ": max " << d.max << ", mean " << d.mean << ", " << d.pixels_over
                                       << " pixels over " << tolerance.pixel);
  }
}

}  // namespace avt::test
