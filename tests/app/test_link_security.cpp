// The link secured with DDS Security (docs/DEPLOYMENT.md, "Securing the link"), in two network
// namespaces this test makes (root), joined by a veth pair: the cell at 10.78.0.1, the station
// at 10.78.0.2 — and three intruders beside the station, each publishing operator commands (the
// deadman released, then pressed: an engage) for 5 s: (a) a participant with no credentials,
// (b) one with a certificate of another CA (its subject the station's), (c) one with a valid
// certificate (a viewer's) whose permissions do not grant the command, on a DDS that ignores its
// own permissions (tests/link/rogue_access_control.c). A packet capture (tcpdump) on the cell's
// veth shows what crosses the wire in clear; with security off the same check finds the joints
// and the commands, so it can fail. Every wait is bounded; the namespaces are removed whatever
// happens.
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "processes.h"
#include "test_support.h"

namespace {

using namespace avt::test::processes;
namespace fs = std::filesystem;

const char* const kCellAddress = "10.78.0.1";
const char* const kStationAddress = "10.78.0.2";
const double kIntruderStylus[3] = {0.3, -0.2, 0.7};  // where the intruders would take the tool (m, B)

// cell <-> station, one veth pair
class Namespaces {
 public:
  Namespaces() : id_(std::to_string(getpid() % 100000)), cell_("avsc" + id_), station_("avss" + id_) {
    if (geteuid() != 0) return;
    const std::string q = " >/dev/null 2>&1";
    ok_ = Shell("ip netns add " + cell_ + q) == 0 && Shell("ip netns add " + station_ + q) == 0 &&
          Shell("ip link add vc netns " + cell_ + " type veth peer name vs netns " + station_ + q) == 0 &&
          Shell("ip -n " + cell_ + " addr add " + kCellAddress + "/24 dev vc" + q) == 0 &&
          Shell("ip -n " + station_ + " addr add " + kStationAddress + "/24 dev vs" + q) == 0;
    for (const auto& [ns, dev] : {std::pair{cell_, "vc"}, {station_, "vs"}}) {
      ok_ = ok_ && Shell("ip -n " + ns + " link set " + dev + " up" + q) == 0 && Shell("ip -n " + ns + " link set lo up" + q) == 0;
    }
  }
  ~Namespaces() {
    for (const auto& ns : {cell_, station_}) Shell("ip netns del " + ns + " >/dev/null 2>&1");
  }
  bool ok() const { return ok_; }
  std::vector<std::string> In(const std::string& ns, std::vector<std::string> args) const {
    args.insert(args.begin(), {"/usr/sbin/ip", "netns", "exec", ns});
    return args;
  }
  const std::string& cell() const { return cell_; }
  const std::string& station() const { return station_; }

 private:
  std::string id_, cell_, station_;
  bool ok_ = false;
};

// The credentials the tests use, made once by the CLI: this cell's (cell, station, a viewer) and
// another CA's (whose "station" is the intruder (b))
struct Credentials {
  fs::path dir, ours, other;
};

const Credentials& TheCredentials() {
  static Credentials c = [] {
    Credentials k;
    k.dir = avt::test::ScratchDir("link_security_credentials");
    k.ours = k.dir / "ours";
    k.other = k.dir / "other";
    const std::string q = " >" + (k.dir / "init.out").string() + " 2>&1";
    REQUIRE(Shell(Bin("avteleop") + " security init " + k.ours.string() + q) == 0);
    REQUIRE(Shell(Bin("avteleop") + " security issue " + k.ours.string() + " viewer --role viewer" + q) == 0);
    REQUIRE(Shell(Bin("avteleop") + " security init " + k.other.string() + q) == 0);
    return k;
  }();
  return c;
}

// A scenario whose operator never presses the deadman: the station is there, idle
fs::path IdleScenario(const fs::path& dir) {
  const fs::path file = dir / "idle.toml";
  std::ofstream(file) << "name = \"the operator idle\"\ncell = \""
                      << (avt::test::SourceDir() / "assets/cells/teleoperation.toml").string()
                      << "\"\nduration = 30.0\n[operator]\nspeed = 0.05\n[[operator.step]]\naction = \"wait\"\ntime = 30.0\n";
  return file;
}

std::vector<std::string> Cell(const Namespaces& ns, const std::string& scenario, double duration, const fs::path& log,
                              const std::string& security) {
  return ns.In(ns.cell(), {Bin("avteleop"), "cell", "--scenario", scenario, "--duration", std::to_string(duration),
                           "--wait", "20", "--interface", "vc", "--peer", kStationAddress, "--domain", "9",
                           "--security", security, "--log", log.string()});
}

std::vector<std::string> Station(const Namespaces& ns, const std::string& scenario, double duration,
                                 const std::string& security) {
  return ns.In(ns.station(), {Bin("avteleop"), "station", "--scenario", scenario, "--duration", std::to_string(duration),
                              "--wait", "20", "--interface", "vs", "--peer", kCellAddress, "--domain", "9",
                              "--security", security});
}

std::vector<std::string> Intruder(const Namespaces& ns, std::vector<std::string> how) {
  std::vector<std::string> args = {Bin("link_intruder"), "--domain", "9", "--interface", "vs", "--peer", kCellAddress,
                                   "--for", "5", "--stylus", "0.3,-0.2,0.7"};
  args.insert(args.end(), how.begin(), how.end());
  return ns.In(ns.station(), args);
}

// "link_intruder: participant 0110a9b47658d9e64ca3444f" -> Cyclone's words "110a9b4:7658d9e6:4ca3444f"
std::string ParticipantWords(const std::string& output, const char* marker) {
  const size_t at = output.find(marker);
  if (at == std::string::npos) return {};
  const std::string hex = output.substr(at + std::strlen(marker), 24);
  if (hex.size() != 24) return {};
  char words[40];
  std::snprintf(words, sizeof words, "%lx:%lx:%lx", std::stoul(hex.substr(0, 8), nullptr, 16),
                std::stoul(hex.substr(8, 8), nullptr, 16), std::stoul(hex.substr(16, 8), nullptr, 16));
  return words;
}

// "...; participant 0a1b...(24 hex)" -> the 12 bytes
std::array<uint8_t, 12> GuidPrefix(const std::string& output, const char* marker) {
  std::array<uint8_t, 12> p{};
  const size_t at = output.find(marker);
  REQUIRE_MESSAGE(at != std::string::npos, "no '" << marker << "' in:\n" << output);
  const std::string hex = output.substr(at + std::strlen(marker), 24);
  for (size_t i = 0; i < 12; ++i) p[i] = static_cast<uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
  return p;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The RTPS messages of a pcap file (Ethernet, IPv4, UDP) sent by the given participants.
std::vector<std::string> RtpsFrom(const fs::path& pcap, const std::vector<std::array<uint8_t, 12>>& senders,
                                  size_t* all_packets) {
  const std::string bytes = ReadAll(pcap);
  std::vector<std::string> out;
  *all_packets = 0;
  if (bytes.size() < 24) return out;
  size_t at = 24;
  while (at + 16 <= bytes.size()) {
    uint32_t caplen = 0;
    std::memcpy(&caplen, bytes.data() + at + 8, 4);
    at += 16;
    if (at + caplen > bytes.size()) break;
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data() + at);
    ++*all_packets;
    if (caplen > 14 + 20 + 8 && p[12] == 0x08 && p[13] == 0x00 && p[14 + 9] == 17) {  // IPv4, UDP
      const size_t ip = static_cast<size_t>(p[14] & 0x0f) * 4;
      const size_t udp = 14 + ip, payload = udp + 8;
      if (caplen >= payload + 20 && std::memcmp(p + payload, "RTPS", 4) == 0) {
        for (const auto& s : senders) {
          if (std::memcmp(p + payload + 8, s.data(), 12) == 0) {
            out.emplace_back(reinterpret_cast<const char*>(p + payload), caplen - payload);
            break;
          }
        }
      }
    }
    at += caplen;
  }
  return out;
}

// Where `n` consecutive little-endian doubles within `tolerance` of `values` lie in the messages:
// their bytes (empty: nowhere)
std::string FindDoubles(const std::vector<std::string>& messages, const double* values, int n, double tolerance) {
  for (const auto& m : messages) {
    for (size_t o = 0; o + 8 * static_cast<size_t>(n) <= m.size(); ++o) {
      bool all = true;
      for (int k = 0; k < n && all; ++k) {
        double v;
        std::memcpy(&v, m.data() + o + 8 * static_cast<size_t>(k), 8);
        all = std::isfinite(v) && std::fabs(v - values[k]) <= tolerance;
      }
      if (all) return m.substr(o, 8 * static_cast<size_t>(n));
    }
  }
  return {};
}

bool Contains(const std::vector<std::string>& messages, const std::string& what) {
  for (const auto& m : messages) {
    if (m.find(what) != std::string::npos) return true;
  }
  return false;
}

#define REQUIRE_NAMESPACES(ns)                                                           \
  if (!(ns).ok()) {                                                                      \
    if (geteuid() != 0) {                                                                \
      MESSAGE("skipped: network namespaces need root (ip netns); run the suite as root"); \
      return;                                                                            \
    }                                                                                    \
    FAIL("could not make the test's network namespaces (ip netns, veth)");               \
  }

// One run: the cell, the station (`scenario`), the intruders once the two sites are up; with a
// capture on the cell's veth when `capture` is set.
struct Run {
  std::string cell, station;
  std::vector<std::string> intruders;
  std::vector<avt::test::CsvRow> rows;
  int cell_status = -1, station_status = -1;
};

Run RunWithIntruders(const Namespaces& ns, const fs::path& dir, const std::string& scenario, const std::string& security,
                     const std::vector<std::vector<std::string>>& intruders, const fs::path& capture) {
  Run r;
  std::unique_ptr<Process> tcpdump;
  if (!capture.empty()) {
    tcpdump = std::make_unique<Process>(
        ns.In(ns.cell(), {"/usr/bin/tcpdump", "-i", "vc", "-U", "-n", "-s", "0", "-w", capture.string(), "udp"}),
        dir / "tcpdump.out");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  Process cell(Cell(ns, scenario, 9.0, dir / "cell.csv", security), dir / "cell.out");
  Process station(Station(ns, scenario, 9.0, security), dir / "station.out");
  REQUIRE_MESSAGE(cell.WaitFor("the operator station is there", 25.0), cell.Output());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // engaged (1 s into the script)
  std::vector<std::unique_ptr<Process>> running;
  for (size_t i = 0; i < intruders.size(); ++i) {
    running.push_back(std::make_unique<Process>(Intruder(ns, intruders[i]), dir / ("intruder" + std::to_string(i) + ".out")));
  }
  for (auto& p : running) p->Wait(20.0);
  r.cell_status = cell.Wait(30.0);
  r.station_status = station.Wait(30.0);
  if (tcpdump) {
    tcpdump->Kill(SIGINT);
    tcpdump->Wait(5.0);
  }
  r.cell = cell.Output();
  r.station = station.Output();
  for (auto& p : running) r.intruders.push_back(p->Output());
  r.rows = avt::test::ReadCsvLog(dir / "cell.csv");
  return r;
}

std::vector<std::vector<std::string>> ThreeIntruders(const Credentials& c) {
  return {{"--plain"},
          {"--credentials", c.other.string(), "station"},
          {"--credentials", c.ours.string(), "viewer", "--rogue-access-control",
           (avt::test::BinaryDir() / "lib/librogue_access_control.so").string()}};
}

// Each intruder reported once by the cell, by its participant or its certificate, and why.
void CheckRefusedOnce(const Run& r) {
  const std::string a = ParticipantWords(r.intruders[0], "participant ");
  const std::string c = ParticipantWords(r.intruders[2], "participant ");
  REQUIRE(!a.empty());
  REQUIRE(!c.empty());
  CHECK(Count(r.cell, "DDS Security refused participant " + a + ": it has no DDS Security credentials") == 1);
  CHECK(Count(r.cell, "DDS Security refused participant with the certificate /O=avteleop/CN=station: its authentication "
                      "failed: Certificate not valid") == 1);
  CHECK(Count(r.cell, "DDS Security refused participant " + c +
                          ": its permissions do not allow it to publish rt/avteleop/operator_command") == 1);
  CHECK(r.cell.find("1 station session(s), 3 participant(s) refused by DDS Security") != std::string::npos);
}

}  // namespace

TEST_CASE("link security: intruders' commands never reach the robot of an engaged operator") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const Credentials& c = TheCredentials();
  const fs::path dir = avt::test::ScratchDir("link_security_engaged");
  const Run r = RunWithIntruders(ns, dir, Scenario("experiment1_three_points"), c.ours.string(), ThreeIntruders(c), {});
  INFO("cell:\n" << r.cell << "\nstation:\n" << r.station << "\nintruders:\n" << r.intruders[0] << r.intruders[1]
                 << r.intruders[2]);
  REQUIRE(r.cell_status == 0);
  REQUIRE(r.station_status == 0);
  CheckRefusedOnce(r);
  // every command the robot site acted on is the station's: its scripted hand from the tool towards
  // goal 1, never the intruders' point; and the robot followed it (engaged, moving)
  bool engaged = false;
  double farthest_from_intruders = 1e9, start_x = 0.0, last_x = 0.0;
  for (const auto& row : r.rows) {
    if (row["indicator"] == "engaged") engaged = true;
    if (row["stylus_x"].empty()) continue;
    const double dx = row.Number("stylus_x") - kIntruderStylus[0], dy = row.Number("stylus_y") - kIntruderStylus[1],
                 dz = row.Number("stylus_z") - kIntruderStylus[2];
    farthest_from_intruders = std::min(farthest_from_intruders, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  start_x = r.rows.front().Number("x");
  last_x = r.rows.back().Number("x");
  MESSAGE("the commands' stylus never nearer the intruders' point than " << farthest_from_intruders * 1e3
                                                                         << " mm; the tool's x " << start_x << " -> " << last_x);
  CHECK(engaged);
  CHECK(farthest_from_intruders > 0.1);
  CHECK(std::fabs(last_x - start_x) > 0.02);  // the station's script moved it (towards goal 1)
}

TEST_CASE("link security: an idle robot stays still under intruders, and nothing crosses the wire in clear") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const Credentials& c = TheCredentials();
  const fs::path dir = avt::test::ScratchDir("link_security_idle");
  const std::string idle = IdleScenario(dir).string();
  const char* const q_columns[] = {"q1", "q2", "q3", "q4", "q5", "q6"};

  // secured: the three intruders, the capture
  const fs::path secured_dir = dir / "secured";
  fs::create_directories(secured_dir);
  const Run s = RunWithIntruders(ns, secured_dir, idle, c.ours.string(), ThreeIntruders(c), secured_dir / "wire.pcap");
  INFO("secured cell:\n" << s.cell << "\nstation:\n" << s.station);
  REQUIRE(s.cell_status == 0);
  REQUIRE(s.station_status == 0);
  CheckRefusedOnce(s);
  for (const auto& row : s.rows) {
    CHECK(row["indicator"] != "engaged");
    for (const char* q : q_columns) CHECK(row[q] == s.rows.front()[q]);  // exactly unchanged
  }

  // plain (the control): the intruder without credentials is heard and engages the robot; the
  // same capture check finds the joints and the commands
  const fs::path plain_dir = dir / "plain";
  fs::create_directories(plain_dir);
  const Run p = RunWithIntruders(ns, plain_dir, idle, "off", {{"--plain"}}, plain_dir / "wire.pcap");
  INFO("plain cell:\n" << p.cell);
  REQUIRE(p.cell_status == 0);
  CHECK(p.cell.find("THE LINK IS NOT SECURED") != std::string::npos);
  {  // the intruder's commands were taken: its session alternates with the station's
    const size_t at = p.cell.find(" station session(s)");
    REQUIRE(at != std::string::npos);
    const size_t b = p.cell.rfind(' ', at - 1);
    const int sessions = std::stoi(p.cell.substr(b + 1, at - b - 1));
    MESSAGE("security off: " << sessions << " station sessions seen by the cell");
    CHECK(sessions >= 2);
  }
  // ... and the robot site acted on them: the intruder's point is in the cell's log (the idle
  // station's released deadman alternating with the intruder's pressed one keeps it from engaging)
  const auto intruders_rows = [](const Run& run) {
    int n = 0;
    for (const auto& row : run.rows) {
      if (row["stylus_x"].empty()) continue;
      n += std::fabs(row.Number("stylus_x") - kIntruderStylus[0]) < 1e-6 &&
           std::fabs(row.Number("stylus_y") - kIntruderStylus[1]) < 1e-6 &&
           std::fabs(row.Number("stylus_z") - kIntruderStylus[2]) < 1e-6;
    }
    return n;
  };
  MESSAGE("periods on the intruder's command: security off " << intruders_rows(p) << ", on " << intruders_rows(s));
  CHECK(intruders_rows(p) > 0);
  CHECK(intruders_rows(s) == 0);

  // the wire: the sites' own messages (their GUID prefixes), not the intruders'
  const auto look = [&](const Run& run, const fs::path& pcap, const std::string& what) {
    const std::vector<std::array<uint8_t, 12>> sites = {GuidPrefix(run.cell, "participant "),
                                                        GuidPrefix(run.station, "participant ")};
    size_t packets = 0;
    const auto messages = RtpsFrom(pcap, sites, &packets);
    MESSAGE(what << ": " << packets << " packets captured, " << messages.size() << " RTPS messages of the two sites");
    CHECK(messages.size() > 500);
    return messages;
  };
  const auto plain_messages = look(p, plain_dir / "wire.pcap", "security off");
  const auto secured_messages = look(s, secured_dir / "wire.pcap", "security on");
  // the robot's joints at rest (the log's first row: the same in both runs) and the station's
  // idle stylus as the cell logged it
  double q0[6], stylus[3];
  for (int i = 0; i < 6; ++i) q0[i] = s.rows.front().Number(q_columns[i]);
  for (int i = 0; i < 3; ++i) stylus[i] = s.rows.back().Number(i == 0 ? "stylus_x" : i == 1 ? "stylus_y" : "stylus_z");
  const std::string joints = FindDoubles(plain_messages, q0, 6, 1e-6);
  const std::string command = FindDoubles(plain_messages, stylus, 3, 1e-6);
  CHECK_MESSAGE(!joints.empty(), "security off: the joint values are on the wire in clear");
  CHECK_MESSAGE(!command.empty(), "security off: the operator's command is on the wire in clear");
  // the topics' types are named only in discovery (the permissions documents the handshake
  // carries, signed not secret, name the topics)
  CHECK(Contains(plain_messages, "avteleop_msgs::msg::dds_::OperatorCommand_"));
  CHECK(Contains(plain_messages, "base_link"));  // (the joint names travel only to a joint_states reader: none here)
  // on: none of it
  if (!joints.empty()) CHECK_FALSE(Contains(secured_messages, joints));
  if (!command.empty()) CHECK_FALSE(Contains(secured_messages, command));
  CHECK(FindDoubles(secured_messages, q0, 6, 1e-6).empty());
  CHECK(FindDoubles(secured_messages, stylus, 3, 1e-6).empty());
  CHECK_FALSE(Contains(secured_messages, "avteleop_msgs::msg::dds_::"));
  CHECK_FALSE(Contains(secured_messages, "sensor_msgs::msg::dds_::JointState_"));
  CHECK_FALSE(Contains(secured_messages, "base_link"));
}

TEST_CASE("link security: a site with bad credentials is refused, naming the file and the check") {
  const Credentials& c = TheCredentials();
  const fs::path dir = avt::test::ScratchDir("link_security_bad");
  const auto cell_with = [&](const fs::path& credentials) {
    const fs::path out = dir / "cell.out";
    const int status = Shell(Bin("avteleop") + " cell --duration 1 --wait 1 --domain 9 --security " + credentials.string() +
                             " --log " + (dir / "log.csv").string() + " >" + out.string() + " 2>&1");
    return std::make_pair(WEXITSTATUS(status), ReadAll(out));
  };
  // a copy of our credentials, broken one way at a time
  const auto copy = [&](const char* name) {
    const fs::path d = dir / name;
    fs::remove_all(d);
    fs::copy(c.ours, d, fs::copy_options::recursive);
    return d;
  };
  {
    const fs::path d = copy("no_key");
    fs::remove(d / "cell/identity.key");
    const auto [status, out] = cell_with(d);
    CHECK(status == 1);
    CHECK(out.find((d / "cell/identity.key").string() + ": private key: a credential file that does not exist") != std::string::npos);
  }
  {
    const fs::path d = copy("foreign_ca");
    fs::copy_file(c.other / "ca.pem", d / "ca.pem", fs::copy_options::overwrite_existing);
    const auto [status, out] = cell_with(d);
    CHECK(status == 1);
    CHECK(out.find((d / "cell/identity.pem").string() + ": identity certificate: CN=cell,O=avteleop: unable to get local "
                                                         "issuer certificate") != std::string::npos);
  }
  {
    const fs::path d = copy("other_permissions");  // the station's permissions beside the cell's certificate
    fs::copy_file(d / "station/permissions.p7s", d / "cell/permissions.p7s", fs::copy_options::overwrite_existing);
    const auto [status, out] = cell_with(d);
    CHECK(status == 1);
    CHECK(out.find((d / "cell/permissions.p7s").string() + ": permissions: has no grant for the certificate's subject "
                                                           "CN=cell,O=avteleop") != std::string::npos);
  }
  {
    const fs::path d = copy("tampered");  // one byte of the governance changed after signing
    std::string g = ReadAll(d / "governance.p7s");
    const size_t at = g.find("<enable_write_access_control>true");
    REQUIRE(at != std::string::npos);
    g.replace(at + 29, 4, "fals");
    std::ofstream(d / "governance.p7s", std::ios::binary | std::ios::trunc) << g;
    const auto [status, out] = cell_with(d);
    CHECK(status == 1);
    CHECK(out.find((d / "governance.p7s").string() + ": governance: its signature does not verify against the CA") !=
          std::string::npos);
  }
  {  // leaving the machine without security, not said: refused
    const int status = WEXITSTATUS(Shell(Bin("avteleop") + " cell --duration 1 --wait 1 --interface eth0 --log " +
                             (dir / "log.csv").string() + " >" + (dir / "open.out").string() + " 2>&1"));
    CHECK(status == 1);
    CHECK(ReadAll(dir / "open.out").find("link.security: the link on interface 'eth0' leaves this machine and is not "
                                         "secured") != std::string::npos);
  }
}
