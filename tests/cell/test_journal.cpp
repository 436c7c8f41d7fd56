// The journal: records and messages off the loop, the CSV log, write errors.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <chrono>

#include "avt/base/spsc_ring.h"
#include "avt/cell/journal.h"
#include "test_support.h"

TEST_CASE("spsc ring: in order, full drops and counts, nothing allocated once built") {
  avt::SpscRing<int> ring(4);
  int out = 0;
  {
    avt::test::AllocationCounter counter;
    for (int i = 0; i < 6; ++i) ring.Push(i);
    CHECK(counter.count() == 0);
  }
  CHECK(ring.dropped() == 2);
  for (int i = 0; i < 4; ++i) {
    REQUIRE(ring.Pop(&out));
    CHECK(out == i);
  }
  CHECK_FALSE(ring.Pop(&out));
}

TEST_CASE("journal: records become CSV rows under a named header; state text without commas") {
  const auto dir = avt::test::ScratchDir("journal_rows");
  avt::cell::Journal journal;
  REQUIRE(journal.OpenLog(dir / "sub/log.csv", 6));
  {
    avt::test::AllocationCounter counter;
    for (int k = 0; k < 3; ++k) {
      avt::cell::PeriodRecord* r = journal.ClaimRecord();
      REQUIRE(r);
      *r = avt::cell::PeriodRecord{};
      r->t = 0.01 * k;
      r->joints = 6;
      r->q[0] = 0.5;
      r->d = 0.002;
      r->has_force = k > 0;
      r->force = {0.0, 0.0, 3.0};
      r->force_normal = 3.0;
      avt::cell::SetRecordState(r, "holding:", "a reason, with a comma\nand a newline");
      journal.CommitRecord();
    }
    journal.Transition(0.02, avt::safety::State::kNear, avt::safety::State::kEngaged, "");
    CHECK(counter.count() == 0);  // the loop's side: no allocation
  }
  journal.Finish();
  CHECK(journal.log().rows() == 3);
  const auto rows = avt::test::ReadCsvLog(dir / "sub/log.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0]["t"] == "0.000000");
  CHECK(rows[0]["q1"] == "0.500000");
  CHECK(rows[0]["d"] == "0.002000");
  CHECK(rows[0]["force_normal"].empty());  // no compensated reading yet
  CHECK(rows[1]["force_normal"] == "3.0000");
  CHECK(rows[2]["state"] == "holding:a reason; with a comma;and a newline");
  CHECK(rows[0].names().back() == "tz");
}

TEST_CASE("journal: a log that cannot be written is reported, not ignored") {
  avt::cell::Journal journal;
  if (std::filesystem::exists("/dev/full")) {
    REQUIRE(journal.OpenLog("/dev/full", 6));  // opening works, writing does not
    for (int k = 0; k < 200; ++k) {  // more than stdio's buffer
      avt::cell::PeriodRecord* r = journal.ClaimRecord();
      if (!r) break;
      r->joints = 6;
      journal.CommitRecord();
      journal.Drain();
    }
    journal.Finish();
    CHECK(journal.log().failed());
    CHECK(journal.log().error().find("/dev/full") != std::string::npos);
  }
  avt::cell::Journal missing;
  CHECK_FALSE(missing.OpenLog("/proc/no-such-folder/log.csv", 6));
  CHECK(missing.log().error().find("/proc/no-such-folder/log.csv") != std::string::npos);
}

TEST_CASE("journal: drained between simulated periods, the rows reach the file within 0.1 s of wall time") {
  // a run in simulated time has no writer thread: before, its rows sat in stdio's buffer until the
  // end, and a SIGKILL lost them (issue 23)
  const auto dir = avt::test::ScratchDir("journal_flush");
  avt::cell::Journal journal;
  REQUIRE(journal.OpenLog(dir / "log.csv", 6));
  const auto size_on_disk = [&] { return std::filesystem::file_size(dir / "log.csv"); };
  const auto push_row = [&](int k) {
    avt::cell::PeriodRecord* r = journal.ClaimRecord();
    REQUIRE(r);
    *r = avt::cell::PeriodRecord{};
    r->t = 0.01 * k;
    r->joints = 6;
    journal.CommitRecord();
  };
  push_row(0);
  journal.Drain();  // the first drain flushes (the header and the first row)
  const auto first = size_on_disk();
  CHECK(first > 0);
  push_row(1);
  std::this_thread::sleep_for(std::chrono::duration<double>(avt::cell::Journal::kFlushPeriodS + 0.02));
  journal.Drain();
  CHECK(size_on_disk() > first);  // the second row is on disk while the log is still open
  journal.Finish();
  CHECK(avt::test::ReadCsvLog(dir / "log.csv").size() == 2);
}
