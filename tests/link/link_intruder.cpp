// An intruder on the link, for the security tests (tests/app/test_link_security.cpp): a DDS
// participant that is not the operator station and publishes operator commands anyway — the
// deadman released, then pressed, the stylus at a point of its own — at 500 Hz for a while.
//
//   link_intruder --domain N --interface IF --peer ADDR --for S [--stylus x,y,z]
//                 [--plain | --credentials DIR SITE [--rogue-access-control LIB]]
//
//   --plain            no DDS Security (a participant with no credentials)
//   --credentials      DDS Security with DIR's CA, governance and SITE's identity and permissions
//                      (a certificate of another CA: DIR made by another `security init`)
//   --rogue-access-control LIB   the access control plugin wrapped by LIB, which lets this
//                      participant create the writers its own permissions deny (a DDS that does
//                      not enforce its permissions locally; the cell's check is the remote one)
//
// It writes with Cyclone DDS's C API directly (not avt::link::DdsLink, whose own checks would
// stop it) and prints its GUID prefix and what it wrote. Exit 0 when it could publish at all.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include <dds/dds.h>

#include "avt/link/dds_link.h"
#include "avteleop_msgs.h"
#include "wire.h"

namespace {

void Usage() {
  std::fprintf(stderr, "usage: link_intruder --domain N --interface IF --peer ADDR --for S [--stylus x,y,z] "
                       "[--plain | --credentials DIR SITE [--rogue-access-control LIB]]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  std::string interface = "lo", peer = "127.0.0.1", dir, site, rogue;
  double duration = 5.0, x = 0.3, y = -0.2, z = 0.7;
  bool plain = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] {
      if (i + 1 >= argc) Usage();
      return std::string(argv[++i]);
    };
    if (a == "--domain") domain = std::atoi(next().c_str());
    else if (a == "--interface") interface = next();
    else if (a == "--peer") peer = next();
    else if (a == "--for") duration = std::atof(next().c_str());
    else if (a == "--plain") plain = true;
    else if (a == "--credentials") { dir = next(); site = next(); }
    else if (a == "--rogue-access-control") rogue = next();
    else if (a == "--stylus") {
      if (std::sscanf(next().c_str(), "%lf,%lf,%lf", &x, &y, &z) != 3) Usage();
    } else Usage();
  }
  if (plain == !dir.empty()) Usage();
  const std::string xml = "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"" + interface +
                          "\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
                          "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>"
                          "<Peers><Peer address=\"" + peer + "\"/></Peers></Discovery></Domain></CycloneDDS>";
  const dds_entity_t dds_domain = dds_create_domain(static_cast<dds_domainid_t>(domain), xml.c_str());
  if (dds_domain < 0) {
    std::fprintf(stderr, "link_intruder: no domain on %s\n", interface.c_str());
    return 1;
  }
  dds_qos_t* qos = dds_create_qos();
  if (!plain) {
    // the link's own properties for these files; a rogue swaps the access control library, and
    // tells it where the builtin one it wraps is
    for (const auto& [name, value] : avt::link::SecurityProperties(avt::link::CredentialsIn(dir, site))) {
      std::string v = value;
      if (!rogue.empty() && name == "dds.sec.access.library.path") {
        setenv("AVT_BUILTIN_ACCESS_CONTROL", value.c_str(), 1);
        v = std::filesystem::absolute(rogue).string();
      }
      if (!rogue.empty() && name == "dds.sec.access.library.init") v = "init_rogue_access_control";
      if (!rogue.empty() && name == "dds.sec.access.library.finalize") v = "finalize_rogue_access_control";
      dds_qset_prop(qos, name.c_str(), v.c_str());
    }
  }
  const dds_entity_t participant = dds_create_participant(static_cast<dds_domainid_t>(domain), qos, nullptr);
  dds_delete_qos(qos);
  if (participant < 0) {
    std::fprintf(stderr, "link_intruder: no participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  dds_guid_t guid;
  dds_get_guid(participant, &guid);
  std::printf("link_intruder: participant ");
  for (int i = 0; i < 12; ++i) std::printf("%02x", guid.v[i]);
  std::printf(" (%s)\n", plain ? "no credentials" : (dir + " " + site).c_str());
  const dds_entity_t topic = dds_create_topic(participant, &avteleop_msgs_msg_dds__OperatorCommand__desc,
                                              "rt/avteleop/operator_command", nullptr, nullptr);
  if (topic < 0) {
    std::fprintf(stderr, "link_intruder: no topic: %s\n", dds_strretcode(topic));
    return 1;
  }
  dds_qos_t* wq = dds_create_qos();
  dds_qset_reliability(wq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(wq, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_deadline(wq, DDS_MSECS(50));  // what the cell requests (the default [link] timeout)
  const dds_entity_t writer = dds_create_writer(participant, topic, wq, nullptr);
  dds_delete_qos(wq);
  if (writer < 0) {
    std::fprintf(stderr, "link_intruder: no writer: %s\n", dds_strretcode(writer));
    return 1;
  }
  std::fflush(stdout);
  std::random_device random;
  const uint64_t session = (static_cast<uint64_t>(random()) << 32) | random() | 1;
  avteleop_msgs_msg_dds__OperatorCommand_ message{};
  char frame[] = "base_link";
  message.header.frame_id = frame;
  const auto t0 = std::chrono::steady_clock::now();
  uint64_t written = 0;
  for (uint64_t k = 1;; ++k) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t >= duration) break;
    avt::cell::OperatorCommand c;
    c.sequence = k;
    c.stamp_s = t;
    c.stylus_read = c.stylus_finite = true;
    c.stylus_stamp_s = t;
    c.stylus = {x, y, z};
    c.deadman = t > 0.3 && (static_cast<int>(t) % 2 == 0 || t > 1.0);  // released, then pressed: an engage
    const double wall = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    avt::link::wire::ToWire(c, session, wall, &message);
    message.header.frame_id = frame;
    if (dds_write(writer, &message) >= 0) ++written;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::printf("link_intruder: wrote %llu commands in %.1f s\n", static_cast<unsigned long long>(written), duration);
  dds_delete(participant);
  dds_delete(dds_domain);  // no DDS thread left encrypting into the exit, where OpenSSL is gone
  return 0;
}
