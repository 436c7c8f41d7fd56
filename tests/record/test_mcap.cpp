// The MCAP writer and reader of core/record: structure, CRCs, indexes, a file cut short at any
// byte, corruption, a full disk; the period message's round trip. (The reference reader's view of
// the same files: check_recording.mjs, run by recording_test.sh.)
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "avt/mcap/cdr.h"
#include "avt/mcap/mcap.h"
#include "avt/record/recording.h"
#include "avt/record/session_recorder.h"
#include "test_support.h"

using namespace avt::mcap;
using avt::record::DecodePeriodState;
using avt::record::EncodePeriodState;

namespace {

std::vector<uint8_t> ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::filesystem::path& p, const uint8_t* data, size_t n) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
}

// 2 channels, `n` messages each 10 ms apart, chunks of ~2 KiB: many chunks
std::filesystem::path Sample(const std::filesystem::path& dir, int n, const std::string& compression = "zstd") {
  const auto file = dir / ("sample_" + (compression.empty() ? std::string("none") : compression) + ".mcap");
  McapWriter w;
  McapOptions o;
  o.compression = compression;
  o.chunk_bytes = 2048;
  o.chunk_seconds = 1e9;
  o.sync = false;
  REQUIRE_MESSAGE(w.Open(file, o), w.error());
  const uint16_t s = w.AddSchema("test/msg/Counter", "ros2msg", "uint32 n\n");
  const uint16_t a = w.AddChannel(s, "/a", "cdr", {{"k", "v"}});
  const uint16_t b = w.AddChannel(s, "/b", "cdr");
  REQUIRE(w.Attach("cell.toml", "application/toml", "name = \"x\"\n", 5, 6));
  REQUIRE(w.AddMetadata("avteleop", {{"version", "1"}}));
  for (int i = 0; i < n; ++i) {
    CdrWriter c;
    c.U32(static_cast<uint32_t>(i));
    REQUIRE(w.Write(i % 2 ? b : a, 1000000000ull + 10000000ull * i, 0, c.bytes().data(), c.bytes().size()));
  }
  REQUIRE_MESSAGE(w.Close(), w.error());
  CHECK(w.chunk_count() > 5);
  return file;
}

uint32_t Value(const McapMessage& m) {
  CdrReader r(m.data.data(), m.data.size());
  const uint32_t v = r.U32();
  REQUIRE(r.ok());
  return v;
}

}  // namespace

TEST_CASE("CRC-32 is zlib's") {
  CHECK(Crc32("123456789", 9) == 0xCBF43926u);
  CHECK(Crc32("6789", 4, Crc32("12345", 5)) == 0xCBF43926u);  // chained
}

TEST_CASE("a file written is read back whole: schemas, channels, messages in order, attachments, metadata, summary") {
  const auto dir = avt::test::ScratchDir("record_roundtrip");
  for (const std::string compression : {"zstd", "lz4", ""}) {
    CAPTURE(compression);
    const auto file = Sample(dir, 1000, compression);
    McapContent c;
    std::string error;
    REQUIRE_MESSAGE(McapRead(file, &c, &error), error);
    CHECK(c.complete);
    CHECK(c.has_summary);
    CHECK(c.stopped.empty());
    CHECK(c.profile == "ros2");
    CHECK(c.schemas.size() == 1);
    REQUIRE(c.channels.size() == 2);
    CHECK(c.channels.at(1).topic == "/a");
    CHECK(c.channels.at(1).metadata == StringMap{{"k", "v"}});
    REQUIRE(c.messages.size() == 1000);
    for (size_t i = 0; i < c.messages.size(); ++i) {
      CHECK(Value(c.messages[i]) == i);
      CHECK(c.messages[i].sequence == i / 2);  // per channel
      CHECK(c.messages[i].log_time == 1000000000ull + 10000000ull * i);
    }
    REQUIRE(c.attachments.size() == 1);
    CHECK(c.attachments[0].data == "name = \"x\"\n");
    REQUIRE(c.metadata.size() == 1);
    CHECK(c.metadata[0].second == StringMap{{"version", "1"}});
    CHECK(c.valid_bytes == std::filesystem::file_size(file));
  }
}

TEST_CASE("a file cut short at any byte gives every message of its whole chunks; recovered, it is complete") {
  const auto dir = avt::test::ScratchDir("record_truncated");
  for (const std::string compression : {"zstd", "lz4"}) {
  CAPTURE(compression);
  const auto file = Sample(dir, 400, compression);
  const auto bytes = ReadBytes(file);
  McapContent whole;
  std::string error;
  REQUIRE(McapRead(file, &whole, &error));
  size_t previous = 0, cuts = 0;
  for (size_t n = 8; n < bytes.size(); n += 37) {
    const auto cut = dir / "cut.mcap";
    WriteBytes(cut, bytes.data(), n);
    McapContent c;
    REQUIRE(McapRead(cut, &c, &error));
    CHECK(!c.complete);
    CHECK(!c.stopped.empty());
    CHECK(c.valid_bytes <= n);
    // a prefix of the whole file's messages, never fewer than at a shorter cut
    REQUIRE(c.messages.size() <= whole.messages.size());
    for (size_t i = 0; i < c.messages.size(); ++i) CHECK(c.messages[i].data == whole.messages[i].data);
    CHECK(c.messages.size() >= previous);
    previous = c.messages.size();
    ++cuts;
  }
  CHECK(cuts > 50);
  // cut just before the data end: every chunk is there
  const auto cut = dir / "cut.mcap";
  WriteBytes(cut, bytes.data(), bytes.size() - 200);
  McapContent c;
  REQUIRE(McapRead(cut, &c, &error));
  CHECK(c.messages.size() == whole.messages.size());
  const auto recovered = dir / "recovered.mcap";
  REQUIRE_MESSAGE(McapWriteAll(c, recovered, &error), error);
  McapContent r;
  REQUIRE(McapRead(recovered, &r, &error));
  CHECK(r.complete);
  CHECK(r.messages.size() == whole.messages.size());
  CHECK(r.attachments.size() == 1);
  for (size_t i = 0; i < r.messages.size(); ++i) CHECK(r.messages[i].sequence == whole.messages[i].sequence);
  }
}

TEST_CASE("an LZ4 chunk that is damaged anywhere stops the reading there; nothing crashes") {
  const auto dir = avt::test::ScratchDir("record_lz4_damaged");
  const auto file = Sample(dir, 400, "lz4");
  const auto bytes = ReadBytes(file);
  McapContent whole;
  std::string error;
  REQUIRE(McapRead(file, &whole, &error));
  int stopped = 0, flips = 0;
  for (size_t at = 100; at < bytes.size(); at += 53) {
    auto damaged = bytes;
    damaged[at] ^= 0x5a;
    const auto f = dir / "damaged.mcap";
    WriteBytes(f, damaged.data(), damaged.size());
    McapContent c;
    if (!McapRead(f, &c, &error)) continue;  // the header itself: not MCAP
    ++flips;
    REQUIRE(c.messages.size() <= whole.messages.size());
    for (size_t i = 0; i < c.messages.size(); ++i) CHECK(c.messages[i].data == whole.messages[i].data);
    if (!c.stopped.empty()) ++stopped;
  }
  MESSAGE(flips << " damaged files, " << stopped << " stopped early with a reason");
  CHECK(stopped > flips / 2);
}

TEST_CASE("a corrupted chunk stops the reading there, saying where; not MCAP at all is an error") {
  const auto dir = avt::test::ScratchDir("record_corrupt");
  const auto file = Sample(dir, 400, "");
  auto bytes = ReadBytes(file);
  // message 200's value, inside its (uncompressed) chunk: the chunk's CRC catches it
  const uint8_t pattern[] = {0x00, 0x01, 0x00, 0x00, 200, 0x00, 0x00, 0x00};
  const auto found = std::search(bytes.begin(), bytes.end(), std::begin(pattern), std::end(pattern));
  REQUIRE(found != bytes.end());
  const size_t at = static_cast<size_t>(found - bytes.begin()) + 4;
  bytes[at] ^= 0x5A;
  const auto bad = dir / "bad.mcap";
  WriteBytes(bad, bytes.data(), bytes.size());
  McapContent c;
  std::string error;
  REQUIRE(McapRead(bad, &c, &error));
  CHECK(!c.complete);
  MESSAGE("flipped byte " << at << ": " << c.stopped << "; " << c.messages.size() << " messages before it");
  CHECK(c.stopped.find("a chunk whose CRC does not match at byte") != std::string::npos);
  CHECK(c.messages.size() <= 200);
  CHECK(c.messages.size() > 150);  // the chunks before it (~60 messages each)
  // a byte outside the chunks (a message index): the data section's CRC
  auto bytes2 = ReadBytes(file);
  bytes2[bytes2.size() - 300] ^= 0x01;
  WriteBytes(bad, bytes2.data(), bytes2.size());
  REQUIRE(McapRead(bad, &c, &error));
  MESSAGE("flipped byte " << bytes2.size() - 300 << " of " << bytes2.size() << ": " << c.stopped);
  CHECK(!c.complete);
  // a footer whose summary start points past the footer (fuzz_mcap's finding): refused, not read
  auto bytes3 = ReadBytes(file);
  const size_t footer = bytes3.size() - 8 - (1 + 8 + 20);
  REQUIRE(bytes3[footer] == 0x02);
  const uint64_t beyond = 1ull << 40;
  std::memcpy(bytes3.data() + footer + 9, &beyond, 8);
  WriteBytes(bad, bytes3.data(), bytes3.size());
  REQUIRE(McapRead(bad, &c, &error));
  CHECK(!c.complete);
  CHECK(c.stopped.find("summary start") != std::string::npos);
  CHECK(c.messages.size() == 400);
  const auto text = dir / "text.mcap";
  std::ofstream(text) << "name = \"not a recording\"\n";
  CHECK(!McapRead(text, &c, &error));
  CHECK(error.find("not an MCAP file") != std::string::npos);
  CHECK(!McapRead(dir / "absent.mcap", &c, &error));
}

TEST_CASE("a full disk fails the writer with the file and the reason, and nothing crashes") {
  if (!std::filesystem::exists("/dev/full")) return;
  McapWriter w;
  McapOptions o;
  o.chunk_bytes = 1024;
  o.sync = false;
  // /dev/full opens, and every write that reaches it fails with ENOSPC
  if (!w.Open("/dev/full", o)) {
    CHECK(w.error().find("No space left") != std::string::npos);
    return;
  }
  const uint16_t s = w.AddSchema("x", "ros2msg", "uint32 n\n");
  const uint16_t ch = w.AddChannel(s, "/x", "cdr");
  std::vector<uint8_t> payload(512, 7);
  bool failed = false;
  for (int i = 0; i < 1000 && !failed; ++i) failed = !w.Write(ch, static_cast<uint64_t>(i), 0, payload.data(), payload.size());
  CHECK(failed);
  CHECK(w.failed());
  CHECK(w.error().find("/dev/full") != std::string::npos);
  CHECK(w.error().find("No space left") != std::string::npos);
  CHECK(!w.Close());
}

TEST_CASE("a period's message holds the CSV row's every column and decodes back") {
  avt::cell::PeriodRecord r;
  r.t = 12.34;
  r.joints = 6;
  for (int i = 0; i < 6; ++i) r.q[static_cast<size_t>(i)] = 0.1 * i - 0.2;
  r.pose = {0.5, -0.1, 0.3, 3.1, 0.01, -1.2};
  r.p_ref = {0.51, -0.11, 0.31};
  r.o_ref = {3.0, 0.02};
  r.d = 0.0021;
  r.normal = {0.0, 0.0, 1.0};
  r.phi_d = 0.5;
  r.approach_active = true;
  r.has_force = true;
  r.force = {0.1, 0.2, -4.5};
  r.torque = {0.01, 0.02, 0.03};
  r.force_normal = 4.5;
  r.has_haptic_force = true;
  r.haptic_force = {1, 2, 3};
  r.level_norm = {0.1, 0.2, 0.3};
  avt::cell::SetRecordState(&r, "holding:", "watchdog, robot_state late");
  r.indicator = avt::safety::State::kStopped;
  r.tool_speed = 0.02;
  r.has_stylus = true;
  r.stylus = {0.4, 0.0, 0.5};
  r.has_device = true;
  r.device_force = {0.3, 0.2, 0.1};
  r.wall_penetration = 0.001;
  r.has_vision = true;
  r.intrusion = true;
  r.fit_median = 0.0004;
  r.deadman = true;
  r.has_raw_wrench = true;
  r.raw_force = {1.5, -2.5, -11.8};
  r.raw_torque = {0.2, -0.1, 0.05};
  r.workpiece = {0.52, 0.01, 0.27, 0.7071, 0.0, 0.0, 0.7071};
  r.workpiece_version = 3;
  const auto bytes = EncodePeriodState(r);
  avt::cell::PeriodRecord back;
  REQUIRE(DecodePeriodState(bytes.data(), bytes.size(), &back));
  CHECK(back.t == r.t);
  CHECK(back.joints == 6);
  CHECK(back.q == r.q);
  CHECK(back.pose == r.pose);
  CHECK(back.force == r.force);
  CHECK(back.torque == r.torque);
  CHECK(std::string(back.state) == "holding:watchdog; robot_state late");
  CHECK(back.indicator == avt::safety::State::kStopped);
  CHECK(back.stylus == r.stylus);
  CHECK(back.fit_median == r.fit_median);
  CHECK(back.intrusion);
  CHECK(back.deadman);
  CHECK(back.has_raw_wrench);
  CHECK(back.raw_force == r.raw_force);
  CHECK(back.raw_torque == r.raw_torque);
  // a recording made before the fields beyond the CSV's (its message ends at fit_median) decodes
  // with them off
  CHECK(back.workpiece == r.workpiece);
  CHECK(back.workpiece_version == r.workpiece_version);
  const size_t pose_fields = 7 * 8 + 8;  // the workpiece's pose and version (aligned: raw_torque ends on 8)
  const size_t older = bytes.size() - pose_fields - 2 - 6 * 8 - 6;  // two bools, six float64, the alignment before them
  avt::cell::PeriodRecord old_back;
  REQUIRE(DecodePeriodState(bytes.data(), older, &old_back));
  CHECK(old_back.fit_median == r.fit_median);
  CHECK(!old_back.deadman);
  CHECK(!old_back.has_raw_wrench);
  CHECK(old_back.workpiece_version == 0);
  // one made before the workpiece's pose (it ends at raw_torque): the configured pose's defaults
  avt::cell::PeriodRecord middle;
  REQUIRE(DecodePeriodState(bytes.data(), bytes.size() - pose_fields, &middle));
  CHECK(middle.raw_torque == r.raw_torque);
  CHECK(middle.workpiece == avt::cell::PeriodRecord{}.workpiece);
  CHECK(middle.workpiece_version == 0);
  // cut short anywhere else: refused, never read past the end
  for (size_t n = 0; n < bytes.size(); ++n) {
    if (n != older && n != bytes.size() - pose_fields) CHECK(!DecodePeriodState(bytes.data(), n, &back));
  }
}

TEST_CASE("a recording read for playback: periods on the run's time, events, clouds, its cell; cut short, what it holds") {
  const auto dir = avt::test::ScratchDir("mcap_playback");
  const auto file = dir / "session.mcap";
  avt::record::SessionInfo info;
  info.joint_names = {"a1", "a2", "a3", "a4", "a5", "a6"};
  info.metadata = {{"avteleop", "test"}, {"cell", "kr6"}, {"cell_file", "/somewhere/cell.toml"}};
  info.start_epoch_s = 1.8e9;  // the wall clock at t = 0
  avt::cell::StampedCloudExchange clouds;
  info.cloud = &clouds;
  info.cloud_hz = 1.0;
  info.options.chunk_seconds = 0.5;
  info.options.sync = false;
  avt::record::SessionRecorder recorder;
  std::string error;
  REQUIRE_MESSAGE(recorder.Open(file, info, &error), error);
  constexpr int kPeriods = 500;  // 5 s
  for (int k = 0; k < kPeriods; ++k) {
    avt::cell::PeriodRecord r;
    r.t = 0.01 * k;
    r.joints = 6;
    r.q[0] = 0.001 * k;
    r.indicator = k < 300 ? avt::safety::State::kNear : avt::safety::State::kEngaged;
    avt::cell::SetRecordState(&r, k < 300 ? "holding:" : "engaged", k < 300 ? "operator not engaged" : "");
    recorder.OnRecord(r);
    if (k == 300) {
      avt::cell::JournalEvent e;
      e.kind = avt::cell::JournalEvent::Kind::kTransition;
      e.t = r.t;
      e.from = avt::safety::State::kNear;
      e.to = avt::safety::State::kEngaged;
      recorder.OnEvent(e);
    }
    if (k % 100 == 50) {  // vision's cloud, three points with their distance to the model
      clouds.WriteBuffer() = avt::cell::StampedCloud{r.t, {{0.1f, 0.2f, 0.3f, 0.0f}, {0.4f, 0.5f, 0.6f, 0.01f}, {0.7f, 0.8f, 0.9f, 0.02f}}};
      clouds.Publish();
    }
    recorder.OnDrained();
  }
  REQUIRE(recorder.Close());

  avt::record::Recording rec;
  REQUIRE_MESSAGE(avt::record::LoadRecording(file, &rec, &error), error);
  CHECK(rec.note.empty());
  REQUIRE(rec.periods.size() == kPeriods);
  CHECK(rec.start() == 0.0);
  CHECK(rec.end() == doctest::Approx(4.99));
  CHECK(rec.cell_name == "kr6");
  CHECK(rec.cell_file == "/somewhere/cell.toml");
  // the period shown at a time: the last at or before it
  CHECK(rec.PeriodAt(-1.0) == 0);
  CHECK(rec.PeriodAt(2.0) == 200);
  CHECK(rec.PeriodAt(2.005) == 200);
  CHECK(rec.PeriodAt(99.0) == kPeriods - 1);
  CHECK(rec.periods[200].q[0] == doctest::Approx(0.2));
  CHECK(rec.periods[400].indicator == avt::safety::State::kEngaged);
  // the transition, on the run's time axis (not the wall clock's)
  REQUIRE(rec.events.size() == 1);
  CHECK(rec.events[0].t == doctest::Approx(3.0).epsilon(1e-6));
  CHECK(rec.events[0].text == "supervisor: near -> engaged");
  // the clouds, at most 1 Hz, decoded point by point
  REQUIRE(rec.clouds.size() >= 4);
  CHECK(rec.clouds[0].t == doctest::Approx(0.5).epsilon(1e-6));
  REQUIRE(rec.clouds[0].points.size() == 3);
  CHECK(rec.clouds[0].points[1].y == 0.5f);
  CHECK(rec.clouds[0].points[2].distance == 0.02f);
  CHECK(rec.CloudAt(0.4) == -1);
  CHECK(rec.CloudAt(1.7) == 1);

  // cut short (killed): the periods of its whole chunks, and a note saying so
  const auto bytes = ReadBytes(file);
  const auto cut = dir / "cut.mcap";
  WriteBytes(cut, bytes.data(), bytes.size() * 2 / 3);
  avt::record::Recording partial;
  REQUIRE_MESSAGE(avt::record::LoadRecording(cut, &partial, &error), error);
  CHECK(!partial.note.empty());
  CHECK(partial.periods.size() > 50);
  CHECK(partial.periods.size() < kPeriods);
  for (size_t k = 0; k < partial.periods.size(); ++k) CHECK(partial.periods[k].t == rec.periods[k].t);

  // not a recording of ours, not MCAP at all: errors naming the file
  const auto other = Sample(dir, 400);
  CHECK(!avt::record::LoadRecording(other, &partial, &error));
  CHECK(error.find("no /avteleop/period channel") != std::string::npos);
  CHECK(error.find(other.string()) != std::string::npos);
  const auto junk = dir / "junk.mcap";
  WriteBytes(junk, reinterpret_cast<const uint8_t*>("not a recording"), 15);
  CHECK(!avt::record::LoadRecording(junk, &partial, &error));
  CHECK(error.find(junk.string()) != std::string::npos);
}

TEST_CASE("a chunk claiming more than it can hold is refused before anything is allocated for it") {
  // the fuzzer's finding (2026-12-20): an LZ4 chunk of 60 bytes saying it holds ~1 GB; before the
  // bound, the reader allocated and zeroed it (a timeout under the fuzzer, memory on a device)
  const auto file = avt::test::SourceDir() / "tests/fuzz/corpus/fuzz_mcap/lz4_claims_4gib.mcap";
  McapContent c;
  std::string error;
  REQUIRE_MESSAGE(McapRead(file, &c, &error), error);
  CHECK(!c.complete);
  CHECK(c.stopped.find("a chunk that says it holds 989855939 bytes (this reader: at most 67108864)") != std::string::npos);
  CHECK(c.messages.size() == 7);  // the chunk before it
}
