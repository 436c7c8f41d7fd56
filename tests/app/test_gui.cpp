// The desktop GUI under a virtual X server: it starts, renders frames, reacts to injected key
// presses (the deadman engages, the zoom brings the tool closer), and its screenshot shows what
// it should (the state colour on the tool, the abort button).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include <doctest/doctest.h>

#include "avt/render/image.h"
#include "avt/safety/supervisor.h"
#include "sanitized.h"
#include "avt/treatment/treatment_map.h"
#include "test_support.h"

namespace {

struct GuiRun {
  int status = -1;
  std::string output;
  avt::render::Image shot;
  std::filesystem::path dir;  // its scratch folder (the screenshot, the session's recording)
};

// `avteleop gui` (or `avteleop replay ...` when arguments start with "replay") under Xvfb; a GUI
// session records into its scratch folder (the default would be ./avteleop-out/sessions/)
GuiRun RunGui(const std::string& name, const std::string& arguments, const std::string& environment = "") {
  const auto dir = avt::test::ScratchDir("gui_" + name);
  const auto png = dir / "shot.png";
  const bool replay = arguments.rfind("replay ", 0) == 0;
  const std::string options = " --points 60000 --screenshot " + png.string() + " ";
  const std::string command = environment + "xvfb-run -a -s '-screen 0 1280x800x24' " + std::string(AVT_EXECUTABLE) +
                              (replay ? " " + arguments + options
                                      : " gui --record " + (dir / "session.mcap").string() + options + arguments) +
                              " 2>&1";
  GuiRun r;
  r.dir = dir;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) r.output += buffer;
  r.status = pclose(pipe);
  if (std::filesystem::exists(png)) r.shot = avt::render::ReadPng(png);
  return r;
}

int Count(const avt::render::Image& image, uint8_t r, uint8_t g, uint8_t b) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.At(x, y);
      n += p[0] == r && p[1] == g && p[2] == b;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("the GUI under Xvfb: frames, injected keys, and a screenshot with the expected content") {
  using avt::safety::State;
  using avt::safety::StateColor;
  const avt::safety::Rgb near = StateColor(State::kNear), engaged = StateColor(State::kEngaged);

  // idle: the stylus on the tool, the deadman open: green
  const GuiRun idle = RunGui("idle", "--duration 2.5");
  INFO(idle.output);
  REQUIRE(idle.status == 0);
  CHECK(idle.output.find("state at the end: near") != std::string::npos);
  REQUIRE(idle.shot.width == 1280);
  const int idle_green = Count(idle.shot, near.r, near.g, near.b);
  MESSAGE("idle: " << idle_green << " pixels of the near colour on the tool");
  CHECK(idle_green > 200);
  CHECK(Count(idle.shot, engaged.r, engaged.g, engaged.b) == 0);
  CHECK(Count(idle.shot, 191, 20, 20) > 1000);  // the ABORT button (ImGui, 0.75/0.08/0.08)

  // the deadman pressed at 0.8 s (space), zoomed in twice at 1.4 and 1.8 s (+): engaged, closer
  const GuiRun drive = RunGui("drive", "--duration 3.0 --inject 0.8:space,1.4:plus,1.5:plus:up,1.8:plus,1.9:plus:up");
  INFO(drive.output);
  REQUIRE(drive.status == 0);
  CHECK(drive.output.find("supervisor: near -> engaged") != std::string::npos);
  CHECK(drive.output.find("state at the end: engaged") != std::string::npos);
  const int drive_dark = Count(drive.shot, engaged.r, engaged.g, engaged.b);
  MESSAGE("driving, zoomed 1.56x: " << drive_dark << " pixels of the engaged colour");
  CHECK(drive_dark > 1.5 * idle_green);  // the zoomed view shows the indicator bigger
  CHECK(Count(drive.shot, near.r, near.g, near.b) == 0);
  // the session was recorded (the GUI's default), and its report is the run's
  const auto session = drive.dir / "session.mcap";
  CHECK(drive.output.find("gui: recording the session to " + session.string()) != std::string::npos);
  CHECK(drive.output.find("recording " + session.string() + ": ") != std::string::npos);
  // and its treatment map, beside the recording (nothing pressed: untreated, but saved)
  CHECK(drive.output.find("saved to " + (drive.dir / "session.treatment").string()) != std::string::npos);
  CHECK(avt::treatment::TreatmentMap::LoadFile(drive.dir / "session.treatment").MaxValue(avt::treatment::Quantity::kDwell) == 0.0);
  const auto report = drive.dir / "report";
  REQUIRE(std::system((std::string(AVT_EXECUTABLE) + " report " + session.string() + " --out " + report.string() +
                       " >/dev/null 2>&1").c_str()) == 0);
  std::ifstream in(report / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(summary.find("\"duration_s\"") != std::string::npos);
}

TEST_CASE("a recording replayed in the GUI: the scene at a time, seeking, speed, the end") {
  using avt::safety::State;
  const auto dir = avt::test::ScratchDir("gui_replay");
  const auto mcap = dir / "e1.mcap", csv = dir / "e1.csv";
  REQUIRE(std::system((std::string(AVT_EXECUTABLE) + " run --headless --duration 20 --scenario " +
                       (avt::test::SourceDir() / "assets/scenarios/experiment1_three_points.toml").string() + " --log " +
                       csv.string() + " --record " + mcap.string() + " >" + (dir / "run.out").string() + " 2>&1")
                          .c_str()) == 0);
  const auto rows = avt::test::ReadCsvLog(csv);
  REQUIRE(rows.size() == 2000);
  const std::string at12 = rows[1200]["indicator"];  // t = 12.00 s

  // paused at 12 s: the scene and the state of that period, the indicator's colour on the tool
  const GuiRun still = RunGui("replay_still", "replay " + mcap.string() + " --start 12 --paused --duration 2");
  INFO(still.output);
  REQUIRE(still.status == 0);
  CHECK(still.output.find("replay " + mcap.string() + ": 2000 periods, 0.00-19.99 s") != std::string::npos);
  CHECK(still.output.find("simulated 12.00 s; state at the end: " + at12) != std::string::npos);
  CHECK(still.output.find("replay: stopped at 12.00 s of 19.99 s") != std::string::npos);
  REQUIRE(still.shot.width == 1280);
  State shown = State::kFar;
  for (int k = 0; k <= static_cast<int>(State::kStopped); ++k) {
    if (at12 == avt::safety::StateName(static_cast<State>(k))) shown = static_cast<State>(k);
  }
  const auto colour = avt::safety::StateColor(shown);
  const int tool = Count(still.shot, colour.r, colour.g, colour.b);
  MESSAGE("replay at 12 s: " << tool << " pixels of the " << at12 << " colour");
  CHECK(tool > 200);

  // the treatment map, rebuilt from the recording's periods up to the moment shown: at the end,
  // the run's own (its line: "treatment map: whole workpiece 0.5461 m2, 1.2 % treated; ...")
  const std::string run_out = avt::test::ReadFileText(dir / "run.out");
  const auto run_line = run_out.find("m2, ");
  REQUIRE(run_line != std::string::npos);
  const std::string treated = run_out.substr(run_line + 4, run_out.find(" % treated", run_line) - run_line - 4);
  const GuiRun mapped = RunGui("replay_map", "replay " + mcap.string() + " --start 19.99 --paused --duration 2");
  INFO(mapped.output);
  REQUIRE(mapped.status == 0);
  CHECK(mapped.output.find("gui: treatment map: " + treated + " % treated") != std::string::npos);
  const auto drawn_at = mapped.output.find(" elements drawn)");
  REQUIRE(drawn_at != std::string::npos);
  const int drawn = std::stoi(mapped.output.substr(mapped.output.rfind('(', drawn_at) + 1));
  MESSAGE("replay at the end: " << drawn << " elements of the map drawn, " << treated << " % of the door treated");
  CHECK(drawn > 50);
  // before the first press: nothing yet
  const GuiRun early = RunGui("replay_map_early", "replay " + mcap.string() + " --start 1 --paused --duration 1.5");
  INFO(early.output);
  CHECK(early.output.find("(0 elements drawn)") != std::string::npos);

  // seeking with the keys while paused: d +5 s, d +5 s, a -5 s from 2 s: at 7 s
  const GuiRun seek =
      RunGui("replay_seek", "replay " + mcap.string() + " --start 2 --paused --duration 2.5 --inject 0.5:d,0.6:d:up,1.0:d,1.1:d:up,1.5:a,1.6:a:up");
  INFO(seek.output);
  REQUIRE(seek.status == 0);
  CHECK(seek.output.find("replay: stopped at 7.00 s of 19.99 s") != std::string::npos);

  // playing at 8x from 17 s: at the end in well under 2.5 s, and it stays there, paused
  const GuiRun end = RunGui("replay_end", "replay " + mcap.string() + " --start 17 --speed 8 --duration 2.5");
  INFO(end.output);
  REQUIRE(end.status == 0);
  CHECK(end.output.find("replay: stopped at 19.99 s of 19.99 s") != std::string::npos);
  // play at the end starts over: space at 2 s (the end reached by then), 0.5 s more at 8x
  const GuiRun again =
      RunGui("replay_again", "replay " + mcap.string() + " --start 17 --speed 8 --duration 2.5 --inject 2.0:space,2.1:space:up");
  INFO(again.output);
  REQUIRE(again.status == 0);
  const auto at = again.output.find("replay: stopped at ");
  REQUIRE(at != std::string::npos);
  const double stopped = std::stod(again.output.substr(at + 19));
  MESSAGE("started over at the end: stopped at " << stopped << " s");
  CHECK(stopped > 0.5);
  CHECK(stopped < 15.0);

  // not a recording: an error naming the file, no window
  const GuiRun bad = RunGui("replay_bad", "replay " + csv.string());
  CHECK(bad.status != 0);
  CHECK(bad.output.find(csv.string()) != std::string::npos);
}

TEST_CASE("--xr with no OpenXR runtime falls back to the window with one line saying why") {
  // a runtime manifest that is not there (CI points XR_RUNTIME_JSON at Monado for tests/xr)
  const GuiRun r = RunGui("xr", "--duration 1.0 --xr", "XR_RUNTIME_JSON=/nonexistent/openxr_runtime.json ");
  INFO(r.output);
  CHECK(r.status == 0);
  CHECK(r.output.find("--xr: xrEnumerateInstanceExtensionProperties: XR_ERROR_RUNTIME_UNAVAILABLE (no OpenXR runtime "
                      "installed): using the desktop window") != std::string::npos);
  CHECK(r.output.find("gui: ") != std::string::npos);
}

TEST_CASE("the GUI on the vision cell: the cloud is the cameras' own, registered before the robot may move") {
  // four simulated Kinects render in the cell; vision registers the door on its own thread and
  // hands each checked cloud (1 cm voxels, coloured by the distance to the model) to the window
  const GuiRun run = RunGui("vision", "--duration 6 --cell " + (avt::test::SourceDir() / "assets/cells/vision.toml").string());
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("stopped (vision: registering the workpiece before the task)") != std::string::npos);
  const auto at = run.output.find("clouds from the cell's cameras shown");
  REQUIRE(at != std::string::npos);
  const int clouds = std::stoi(run.output.substr(run.output.rfind("gui: ", at) + 5));
  MESSAGE(clouds << " camera clouds shown in 6 s (the Kinect v2 at 10 Hz)");
  if (avt::test::kSanitized) {
    // under ASan the cell runs at a fifth of real time and vision ten times slower (measured:
    // 1.16 s simulated in 6.5 s, no registration yet, 1 cloud): the pace is checked in the
    // normal build
    MESSAGE("sanitized build: registration and the clouds' pace are checked in the normal build");
  } else {
    CHECK(run.output.find("vision: registration accepted") != std::string::npos);
    CHECK(run.output.find("state at the end: near") != std::string::npos);
    // the clouds keep coming (alone 21 in 6 s; 15 when the suite runs two tests at once on 2
    // cores: vision is the slowest part of this cell, issue 21)
    CHECK(clouds >= 10);
  }
  // the explained points are the colormap's low end (dark blue) over the door, the table, the robot
  REQUIRE(run.shot.width == 1280);
  int blue = 0;
  for (int y = 0; y < run.shot.height; ++y) {
    for (int x = 460; x < 1150; ++x) {  // the 3D view, right of the panel, left of the legend
      const uint8_t* p = run.shot.At(x, y);
      blue += p[2] > 150 && p[0] < 60 && p[1] < 120;
    }
  }
  MESSAGE(blue << " cloud pixels (the colormap's low end) in the 3D view");
  CHECK(blue > 1000);
}
