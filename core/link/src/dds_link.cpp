#include "avt/link/dds_link.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <semaphore>
#include <set>
#include <thread>

#include <dlfcn.h>

#include <dds/dds.h>

#include "avt/base/error.h"
#include "avt/base/input_file.h"
#include "avt/base/spsc_ring.h"
#include "ros2_msgs.h"
#include "wire.h"

namespace avt::link {

namespace {

using Clock = std::chrono::steady_clock;

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A name for DDS's XML configuration: letters, digits and . _ - : only (an interface, an address)
bool PlainName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == ':')) return false;
  }
  return true;
}

std::string DomainConfig(const DdsLinkOptions& o) {
  // loopback has no multicast: discovery by unicast to the peers (said here, not warned by DDS)
  std::string xml = "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"" + o.interface +
                    "\"/></Interfaces>" + (o.interface == "lo" ? "<AllowMulticast>false</AllowMulticast>" : "") +
                    "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
                    "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>";
  std::vector<std::string> peers = o.peers;
  if (peers.empty() && o.interface == "lo") peers.push_back("127.0.0.1");
  if (!peers.empty()) {
    xml += "<Peers>";
    for (const auto& p : peers) xml += "<Peer address=\"" + p + "\"/>";
    xml += "</Peers>";
  }
  xml += "</Discovery>";
  // a secured link traces discovery (to the link's sink, not a file): it says which remote
  // endpoints DDS Security refused
  if (o.security) xml += "<Tracing><Category>discovery</Category><OutputFile>/dev/null</OutputFile></Tracing>";
  xml += "</Domain></CycloneDDS>";
  return xml;
}

struct Qos {
  dds_qos_t* q = dds_create_qos();
  ~Qos() { dds_delete_qos(q); }
};

// What DDS Security refused, from what Cyclone DDS logs: its warnings (an authentication that
// failed names the certificate's subject) and, on a secured link, its discovery trace (a remote
// endpoint "not allowed by security": a participant without credentials, or a writer or reader
// its permissions do not grant). One sink per process (Cyclone has one); the links read it.
// Other warnings and errors are printed to stderr as Cyclone's own sink would.
struct Refusal {
  std::string who;       // the participant: its GUID prefix ("1a2b3c4d:5e6f7081:92a3b4c5"), or its certificate's subject
  std::string local;     // the local endpoint's GUID prefix where the line names one ("" for handshakes)
  std::string what;      // why, in words
};

struct DdsLog {
  std::mutex mutex;
  std::vector<Refusal> refusals;  // the newest, at most kKeep
  uint64_t total = 0;             // refusals ever kept (the index after the newest)
  std::vector<std::string> errors;  // the newest warnings and errors (a participant that DDS refused to create says why there)
  uint64_t errors_total = 0;
  // remote endpoints' topics, from the discovery trace (the refusal line names only the GUID)
  std::vector<std::pair<std::string, std::string>> topics;
  static constexpr size_t kKeep = 256;
};

DdsLog& TheLog() {
  static DdsLog log;
  return log;
}

template <typename T>
void KeepNewest(std::vector<T>* v, T item) {
  if (v->size() >= DdsLog::kKeep) v->erase(v->begin());
  v->push_back(std::move(item));
}

// The GUIDs a line names ("1a2b3c4d:5e6f7081:92a3b4c5:1c1"), in order
std::vector<std::string> Guids(const std::string& m) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < m.size()) {
    const size_t b = m.find_first_of("0123456789abcdef", at);
    if (b == std::string::npos) break;
    size_t e = b;
    int colons = 0;
    while (e < m.size() && (std::isxdigit(static_cast<unsigned char>(m[e])) || m[e] == ':')) {
      colons += m[e] == ':';
      ++e;
    }
    if (colons == 3 && (b == 0 || !std::isalnum(static_cast<unsigned char>(m[b - 1])))) out.push_back(m.substr(b, e - b));
    at = e + 1;
  }
  return out;
}

std::string PrefixOf(const std::string& guid) { return guid.substr(0, guid.rfind(':')); }

std::string Trimmed(std::string m) {
  while (!m.empty() && (m.back() == '\n' || m.back() == '\r')) m.pop_back();
  return m;
}

// the trace (discovery, on secured links only)
void TraceSink(void*, const dds_log_data_t* d) {
  const std::string m = Trimmed(std::string(d->message, d->size));
  DdsLog& log = TheLog();
  if (m.find("SEDP ST0 ") != std::string::npos && m.find(" NEW ") != std::string::npos) {
    // "SEDP ST0 GUID ... writer unnamed: (default).TOPIC/TYPE ... NEW": remember the endpoint's topic
    const auto guids = Guids(m);
    const size_t t = m.find("topic_name=\"");
    if (guids.empty() || t == std::string::npos) return;
    const size_t e = m.find('"', t + 12);
    std::lock_guard<std::mutex> lock(log.mutex);
    KeepNewest(&log.topics, std::make_pair(guids[0], m.substr(t + 12, e - t - 12)));
    return;
  }
  if (m.find("not allowed") == std::string::npos) return;
  const auto guids = Guids(m);
  Refusal r;
  if (m.find("Non secure remote") != std::string::npos && !guids.empty()) {
    r.who = PrefixOf(guids[0]);
    r.what = "it has no DDS Security credentials (an unauthenticated participant): none of its endpoints is matched";
    if (guids.size() > 1) r.local = PrefixOf(guids[1]);
  } else if (m.find("not allowed by security") != std::string::npos && guids.size() >= 2) {
    // "connect_proxy_writer_with_reader (pwr REMOTE) with (rd LOCAL)" or "connect_writer_with_proxy_reader (wr LOCAL) with (prd REMOTE)"
    const bool remote_writer = m.find("(pwr ") != std::string::npos;
    const std::string& remote = remote_writer ? guids[0] : guids[1];
    r.who = PrefixOf(remote);
    r.local = PrefixOf(remote_writer ? guids[1] : guids[0]);
    std::string topic = "a topic";
    {
      std::lock_guard<std::mutex> lock(log.mutex);
      for (auto it = log.topics.rbegin(); it != log.topics.rend(); ++it) {
        if (it->first == remote) {
          topic = it->second;
          break;
        }
      }
    }
    r.what = std::string("its permissions do not allow it to ") + (remote_writer ? "publish " : "subscribe to ") + topic +
             " (its " + (remote_writer ? "writer" : "reader") + " is not matched)";
  } else {
    return;
  }
  std::lock_guard<std::mutex> lock(log.mutex);
  KeepNewest(&log.refusals, std::move(r));
  ++log.total;
}

void LogSink(void*, const dds_log_data_t* d) {
  const std::string m = Trimmed(std::string(d->message, d->size));
  DdsLog& log = TheLog();
  if (m.find("handshake") != std::string::npos && m.find("failed") != std::string::npos) {
    // "Begin handshake reply failed: Certificate not valid: error: ...; subject: /O=avteleop/CN=station(code: 200)"
    Refusal r;
    const size_t s = m.find("subject: ");
    r.who = s == std::string::npos ? "a participant" : "with the certificate " + m.substr(s + 9, m.find("(code", s) - s - 9);
    const size_t colon = m.find(": ");
    r.what = "its authentication failed: " + (colon == std::string::npos ? m : m.substr(colon + 2, s == std::string::npos
                                                                                                        ? std::string::npos
                                                                                                        : s - colon - 2));
    while (!r.what.empty() && (r.what.back() == ';' || r.what.back() == ' ')) r.what.pop_back();
    std::lock_guard<std::mutex> lock(log.mutex);
    KeepNewest(&log.refusals, std::move(r));
    ++log.total;
    return;
  }
  {
    std::lock_guard<std::mutex> lock(log.mutex);
    KeepNewest(&log.errors, m);
    ++log.errors_total;
  }
  std::fprintf(stderr, "[avteleop] dds: %s\n", m.c_str());
}

void InstallLogSinks() {
  static std::once_flag once;
  std::call_once(once, [] {
    dds_set_log_sink(&LogSink, nullptr);
    dds_set_trace_sink(&TraceSink, nullptr);
  });
}

// The DDS domains this process's links made, counted: the last link on a domain deletes it, so
// that none of Cyclone's threads (which encrypt with OpenSSL on a secured link) outlives the links
// into the process's exit, where OpenSSL has been cleaned up.
class DomainRef {
 public:
  DomainRef() = default;
  DomainRef(const DomainRef&) = delete;
  DomainRef& operator=(const DomainRef&) = delete;
  // Takes the domain `id` (made with `xml` when this process has none yet); the DDS return code
  dds_return_t Acquire(int id, const std::string& xml) {
    std::lock_guard<std::mutex> lock(Mutex());
    auto& [entity, users] = Table()[id];
    if (users == 0) {
      const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(id), xml.c_str());
      if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) return d;
      entity = d > 0 ? d : 0;  // made elsewhere in this process (not by a link): not ours to delete
    }
    ++users;
    id_ = id;
    return DDS_RETCODE_OK;
  }
  ~DomainRef() {
    if (id_ < 0) return;
    std::lock_guard<std::mutex> lock(Mutex());
    auto& [entity, users] = Table()[id_];
    if (--users == 0 && entity > 0) {
      dds_delete(entity);
      entity = 0;
    }
  }

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  static std::map<int, std::pair<dds_entity_t, int>>& Table() {
    static std::map<int, std::pair<dds_entity_t, int>> t;
    return t;
  }
  int id_ = -1;
};

// Where this process's Cyclone DDS keeps the DDS Security plugins (Debian: a folder beside the
// library, named after its package)
std::string SecurityPluginDir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) != 0 && info.dli_fname) {
    const std::string lib = info.dli_fname;
    const std::string dir = lib.substr(0, lib.rfind('/'));
    for (const char* sub : {"/libddsc0debian", ""}) {
      const std::string d = dir + sub;
      if (FILE* f = std::fopen((d + "/libdds_security_auth.so").c_str(), "rb")) {
        std::fclose(f);
        return d;
      }
    }
    return dir + "/libddsc0debian";
  }
  return "/usr/lib/x86_64-linux-gnu/libddsc0debian";
}

// what is superseded every period: best effort, the newest only
void Periodic(dds_qos_t* q, double deadline_s) {
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  if (deadline_s > 0.0) dds_qset_deadline(q, static_cast<dds_duration_t>(deadline_s * 1e9));
}

// what changes rarely and a late joiner must get
void Latched(dds_qos_t* q) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
}

struct InCommand {
  cell::OperatorCommand command;
  Clock::time_point arrival;
};
struct InFeedback {
  cell::CellFeedback feedback;
  Clock::time_point arrival;
};

char kFrame[] = "base_link";
// The cloud's points, quantised: x, y, z as int16 millimetres in B (±32.7 m), the distance to the
// modelled surfaces as uint16 tenths of a millimetre (0 to 6.55 m, saturated): 8 bytes a point,
// half of float32's, so twice the points in the same bit rate. The field names carry the units
// (a consumer taking "x" for metres would be wrong by 1000).
char kX[] = "x_mm", kY[] = "y_mm", kZ[] = "z_mm", kDistance[] = "distance_dmm";
constexpr uint32_t kChunkPoints = 1024, kPointStep = 8;

int16_t Millimetres(float m) {
  const float mm = std::round(m * 1000.0f);
  return static_cast<int16_t>(std::clamp(std::isfinite(mm) ? mm : 0.0f, -32767.0f, 32767.0f));
}
uint16_t TenthsOfMillimetre(float m) {
  const float d = std::round(m * 10000.0f);
  return static_cast<uint16_t>(std::clamp(std::isfinite(d) ? d : 65535.0f, 0.0f, 65535.0f));
}

double StampSeconds(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec);
}

}  // namespace

struct DdsLink::Impl {
  DomainRef domain;  // first: released last, after every entity of this link is deleted
  DdsLinkOptions options;
  dds_entity_t participant = 0;
  dds_entity_t command_writer = 0, command_reader = 0;
  dds_entity_t status_writer = 0, status_reader = 0;
  dds_entity_t joints_writer = 0, wrench_writer = 0, tool_writer = 0, workpiece_writer = 0;
  dds_entity_t cloud_writer = 0, cloud_reader = 0;
  dds_entity_t waitset = 0, guard = 0;

  SpscRing<cell::OperatorCommand> out_commands{16};
  SpscRing<cell::CellFeedback> out_feedback{16};
  SpscRing<InCommand> in_commands{64};
  SpscRing<InFeedback> in_feedback{64};
  std::counting_semaphore<> wake{0};
  std::atomic<bool> pending{false}, quit{false};
  std::thread sender, receiver;


  // the receiver's side: the other site's session and the newest counter taken of it
  uint64_t peer = 0, newest = 0;
  bool any = false;
  uint32_t offset_aborts = 0, offset_resets = 0, offset_reregisters = 0;
  uint32_t last_aborts = 0, last_resets = 0, last_reregisters = 0;
  uint64_t last_workpiece_version = UINT64_MAX;
  std::atomic<const char*> last_rejection{nullptr};
  std::string guid_prefix, guid_words;
  // DDS Security's refusals read so far; the participants refused and what was said of them
  uint64_t log_read = 0;
  std::set<std::string> refused_participants, refusals_said;
  bool flood_said = false;

  // the sender's messages, their strings and sequences pointing at storage of their own
  std::vector<std::string> names;
  std::vector<char*> name_pointers;
  std::array<double, wire::kMaxJoints> position{};

  // the delays of what this site reads (the receiver thread writes, delays() reads)
  mutable std::mutex delay_mutex;
  std::vector<double> delays = std::vector<double>(4096, 0.0);
  size_t delay_count = 0;

  // the cloud: the cell's chunk being sent, the station's cloud being gathered and the last whole one
  avteleop_msgs_msg_dds__CloudChunk_ chunk{};
  sensor_msgs_msg_dds__PointField_ fields[4]{};
  std::vector<uint8_t> chunk_bytes;
  uint64_t cloud_counter = 0;
  std::vector<float> gathering;
  uint64_t gathering_cloud = 0;
  uint16_t gathering_next = 0, gathering_count = 0;
  std::mutex cloud_mutex;
  std::vector<float> latest_cloud;
  bool have_cloud = false;
  // the cell: what the station says it received, and the share of the budget used now
  std::atomic<uint32_t> peer_clouds{0}, peer_chunks_lost{0}, peer_queue_us{0};
  uint32_t seen_clouds = 0, seen_chunks_lost = 0;
  size_t cloud_limit = 2048, last_keep = 0;  // starts small: a link's capacity is learnt, not assumed
  // the station: the statuses' queueing delay (receiver thread)
  double base_delay = 1e9, queue_window = 0.0;
  int base_age = 0, queue_samples = 0;
  std::atomic<uint32_t> queue_us{0};

  void RecordDelay(double d) {
    std::lock_guard<std::mutex> lock(delay_mutex);
    delays[delay_count % delays.size()] = d;
    ++delay_count;
  }
};

std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& f) {
  const std::string dir = SecurityPluginDir();
  const auto uri = [](const std::filesystem::path& p) { return "file:" + std::filesystem::absolute(p).string(); };
  return {{"dds.sec.auth.library.path", dir + "/libdds_security_auth.so"},
          {"dds.sec.auth.library.init", "init_authentication"},
          {"dds.sec.auth.library.finalize", "finalize_authentication"},
          {"dds.sec.auth.identity_ca", uri(f.ca)},
          {"dds.sec.auth.identity_certificate", uri(f.certificate)},
          {"dds.sec.auth.private_key", uri(f.private_key)},
          {"dds.sec.access.library.path", dir + "/libdds_security_ac.so"},
          {"dds.sec.access.library.init", "init_access_control"},
          {"dds.sec.access.library.finalize", "finalize_access_control"},
          {"dds.sec.access.permissions_ca", uri(f.ca)},
          {"dds.sec.access.governance", uri(f.governance)},
          {"dds.sec.access.permissions", uri(f.permissions)},
          {"dds.sec.crypto.library.path", dir + "/libdds_security_crypto.so"},
          {"dds.sec.crypto.library.init", "init_crypto"},
          {"dds.sec.crypto.library.finalize", "finalize_crypto"}};
}

DdsLink::DdsLink(Role role, const DdsLinkOptions& options) : role_(role), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  const std::string& src = options.source;
  if (options.domain < 0 || options.domain > 232) {
    throw ConfigError(src, "link.domain", "is " + std::to_string(options.domain) + ": a DDS domain is 0..232");
  }
  if (!PlainName(options.interface)) {
    throw ConfigError(src, "link.interface", "must name a network interface (letters, digits, . _ - :)");
  }
  for (const auto& p : options.peers) {
    if (!PlainName(p)) throw ConfigError(src, "link.peers", "each peer is an address or a host name (letters, digits, . _ - :)");
  }
  if (options.joint_names.size() > static_cast<size_t>(wire::kMaxJoints)) {
    throw ConfigError(src, "robot", "the link carries at most 7 joints");
  }
  if (options.security && options.domain > 230) {  // Cyclone DDS's access control reads domain ids up to 230
    throw ConfigError(src, "link.domain", "is " + std::to_string(options.domain) + ": a secured link's domain is 0..230");
  }
  if (!(options.deadline_s >= 0.0) || !std::isfinite(options.deadline_s)) {
    throw ConfigError(src, "link", "the deadline must be a finite time >= 0");
  }
  {
    std::random_device random;
    const uint64_t r = (static_cast<uint64_t>(random()) << 32) ^ random() ^
                       static_cast<uint64_t>(Clock::now().time_since_epoch().count());
    session_ = r ? r : 1;
  }

  // the domain with this site's network settings (a second link in the same process shares it)
  const std::string xml = DomainConfig(options);
  InstallLogSinks();
  const dds_return_t domain = m.domain.Acquire(options.domain, xml);
  if (domain < 0) {
    throw ConfigError(src, "link.interface",
                      "DDS cannot start on interface '" + options.interface + "' (domain " + std::to_string(options.domain) +
                          "): " + dds_strretcode(domain) + " — is the interface up? (ip link)");
  }
  Qos participant_qos;
  uint64_t log_from = 0;
  if (options.security) {
    CheckCredentials(*options.security, src);  // says which file and which check
    for (const auto& [name, value] : SecurityProperties(*options.security)) {
      dds_qset_prop(participant_qos.q, name.c_str(), value.c_str());
    }
    std::lock_guard<std::mutex> lock(TheLog().mutex);
    log_from = TheLog().errors_total;
  }
  m.participant = dds_create_participant(static_cast<dds_domainid_t>(options.domain), participant_qos.q, nullptr);
  if (m.participant < 0) {
    std::string why;
    {
      DdsLog& log = TheLog();
      std::lock_guard<std::mutex> lock(log.mutex);
      const uint64_t oldest = log.errors_total - log.errors.size();
      for (uint64_t i = std::max(log_from, oldest); i < log.errors_total; ++i) {
        why += "; " + log.errors[static_cast<size_t>(i - oldest)];
      }
    }
    throw ConfigError(src, options.security ? "link.security" : "link.interface",
                      "DDS cannot create a participant on '" + options.interface + "': " + dds_strretcode(m.participant) + why);
  }
  {
    dds_guid_t guid;
    if (dds_get_guid(m.participant, &guid) == DDS_RETCODE_OK) {
      char hex[32];
      for (int i = 0; i < 12; ++i) std::snprintf(hex + 2 * i, 3, "%02x", guid.v[i]);
      m.guid_prefix = hex;
      // as Cyclone's messages write it: three 32-bit words in hex
      char words[40];
      std::snprintf(words, sizeof words, "%x:%x:%x", (guid.v[0] << 24) | (guid.v[1] << 16) | (guid.v[2] << 8) | guid.v[3],
                    (guid.v[4] << 24) | (guid.v[5] << 16) | (guid.v[6] << 8) | guid.v[7],
                    (guid.v[8] << 24) | (guid.v[9] << 16) | (guid.v[10] << 8) | guid.v[11]);
      m.guid_words = words;
    }
    std::lock_guard<std::mutex> lock(TheLog().mutex);
    m.log_read = TheLog().total;
  }
  const auto topic = [&](const dds_topic_descriptor_t* desc, const char* name) {
    const dds_entity_t t = dds_create_topic(m.participant, desc, this->topic(name).c_str(), nullptr, nullptr);
    if (t < 0) throw ConfigError(src, "link", std::string("DDS refused the topic ") + this->topic(name) + ": " + dds_strretcode(t));
    return t;
  };
  const dds_entity_t command_topic = topic(&avteleop_msgs_msg_dds__OperatorCommand__desc, "operator_command");
  const dds_entity_t status_topic = topic(&avteleop_msgs_msg_dds__CellStatus__desc, "cell_status");
  const auto entity = [&](dds_entity_t e, const char* what) {
    if (e < 0) throw ConfigError(src, "link", std::string("DDS refused the ") + what + ": " + dds_strretcode(e));
    return e;
  };
  Qos periodic_read, periodic_write, latched;
  Periodic(periodic_read.q, options.deadline_s);
  Periodic(periodic_write.q, 0.0);  // offered: none (compatible with any requested deadline)
  Latched(latched.q);
  // a writer offers no deadline and a reader requests one: DDS matches those only when offered <=
  // requested, so the writer offers the reader's (both sites read the same cell file)
  Qos command_write;
  Periodic(command_write.q, role == Role::kStation ? options.deadline_s : 0.0);
  Qos status_write;
  Periodic(status_write.q, role == Role::kCell ? options.deadline_s : 0.0);

  m.waitset = entity(dds_create_waitset(m.participant), "waitset");
  m.guard = entity(dds_create_guardcondition(m.participant), "guard condition");
  dds_waitset_attach(m.waitset, m.guard, 0);
  const dds_entity_t cloud_topic = topic(&avteleop_msgs_msg_dds__CloudChunk__desc, "cloud");
  Qos cloud_qos;  // best effort; a few chunks may wait at the reader between takes
  dds_qset_reliability(cloud_qos.q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(cloud_qos.q, DDS_HISTORY_KEEP_LAST, 8);
  dds_qset_durability(cloud_qos.q, DDS_DURABILITY_VOLATILE);
  if (role == Role::kStation) {
    m.cloud_reader = entity(dds_create_reader(m.participant, cloud_topic, cloud_qos.q, nullptr), "cloud reader");
    const dds_entity_t cc = entity(dds_create_readcondition(m.cloud_reader, DDS_ANY_STATE), "read condition");
    dds_waitset_attach(m.waitset, cc, 2);
    m.command_writer = entity(dds_create_writer(m.participant, command_topic, command_write.q, nullptr), "command writer");
    m.status_reader = entity(dds_create_reader(m.participant, status_topic, periodic_read.q, nullptr), "status reader");
    const dds_entity_t rc = entity(dds_create_readcondition(m.status_reader, DDS_ANY_STATE), "read condition");
    dds_waitset_attach(m.waitset, rc, 1);
  } else {
    m.command_reader = entity(dds_create_reader(m.participant, command_topic, periodic_read.q, nullptr), "command reader");
    const dds_entity_t rc = entity(dds_create_readcondition(m.command_reader, DDS_ANY_STATE), "read condition");
    dds_waitset_attach(m.waitset, rc, 1);
    m.status_writer = entity(dds_create_writer(m.participant, status_topic, status_write.q, nullptr), "status writer");
    const dds_entity_t joints_topic = topic(&sensor_msgs_msg_dds__JointState__desc, "joint_states");
    const dds_entity_t wrench_topic = topic(&geometry_msgs_msg_dds__WrenchStamped__desc, "wrench");
    const dds_entity_t tool_topic = topic(&geometry_msgs_msg_dds__PoseStamped__desc, "tool_pose");
    const dds_entity_t workpiece_topic = topic(&geometry_msgs_msg_dds__PoseStamped__desc, "workpiece_pose");
    m.joints_writer = entity(dds_create_writer(m.participant, joints_topic, periodic_write.q, nullptr), "joint state writer");
    m.wrench_writer = entity(dds_create_writer(m.participant, wrench_topic, periodic_write.q, nullptr), "wrench writer");
    m.tool_writer = entity(dds_create_writer(m.participant, tool_topic, periodic_write.q, nullptr), "tool pose writer");
    m.workpiece_writer = entity(dds_create_writer(m.participant, workpiece_topic, latched.q, nullptr), "workpiece writer");
    m.cloud_writer = entity(dds_create_writer(m.participant, cloud_topic, cloud_qos.q, nullptr), "cloud writer");
    m.names = options.joint_names;
    for (auto& n : m.names) m.name_pointers.push_back(n.data());
    // the cloud's fields: int16 x_mm, y_mm, z_mm, uint16 distance_dmm
    char* names[4] = {kX, kY, kZ, kDistance};
    for (uint32_t i = 0; i < 4; ++i) m.fields[i] = {names[i], 2 * i, static_cast<uint8_t>(i < 3 ? 3 : 4), 1};  // INT16, UINT16
    m.chunk.points.header.frame_id = kFrame;
    m.chunk.points.height = 1;
    m.chunk.points.fields = {4, 4, m.fields, false};
    m.chunk.points.point_step = kPointStep;
    m.chunk.points.is_dense = true;
    m.chunk.session = session_;
    m.chunk_bytes.resize(static_cast<size_t>(kChunkPoints) * kPointStep);
  }

  // the sender: what the loop pushed, newest first (older ones are superseded)
  m.sender = std::thread([this] {
    Impl& s = *impl_;
    avteleop_msgs_msg_dds__OperatorCommand_ command{};
    command.header.frame_id = kFrame;
    avteleop_msgs_msg_dds__CellStatus_ status{};
    status.header.frame_id = kFrame;
    sensor_msgs_msg_dds__JointState_ joints{};
    joints.header.frame_id = kFrame;
    geometry_msgs_msg_dds__WrenchStamped_ wrench{};
    wrench.header.frame_id = kFrame;
    geometry_msgs_msg_dds__PoseStamped_ pose{};
    pose.header.frame_id = kFrame;
    double last_views = 0.0;
    while (!s.quit.load(std::memory_order_acquire)) {
      if (!s.wake.try_acquire_for(std::chrono::milliseconds(100))) continue;
      s.pending.store(false, std::memory_order_release);
      const double wall = WallNow();
      if (role_ == Role::kStation) {
        cell::OperatorCommand c;
        bool got = false;
        while (s.out_commands.Pop(&c)) got = true;
        if (!got) continue;
        wire::ToWire(c, session_, wall, &command);
        command.clouds_received = static_cast<uint32_t>(clouds_.load(std::memory_order_relaxed));
        command.cloud_chunks_lost = static_cast<uint32_t>(chunks_lost_.load(std::memory_order_relaxed));
        command.status_queue_us = s.queue_us.load(std::memory_order_relaxed);
        if (dds_write(s.command_writer, &command) >= 0) stats_.sent.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      cell::CellFeedback feedback;
      bool got = false;
      while (s.out_feedback.Pop(&feedback)) got = true;
      if (!got) continue;
      wire::ToWire(feedback, session_, wall, &status);
      if (dds_write(s.status_writer, &status) >= 0) stats_.sent.fetch_add(1, std::memory_order_relaxed);
      // the ROS 2 views of the same period, at most at 100 Hz (the workpiece's pose when it changes)
      const bool views = wall - last_views >= 0.01;
      if (views) last_views = wall;
      const auto n = static_cast<uint32_t>(
          std::min<size_t>(static_cast<size_t>(std::clamp(feedback.joints, 0, wire::kMaxJoints)), s.name_pointers.size()));
      for (size_t i = 0; i < s.position.size(); ++i) s.position[i] = feedback.q[i];
      joints.header.stamp = wire::Stamp(wall);
      joints.name = {n, n, s.name_pointers.data(), false};
      joints.position = {n, n, s.position.data(), false};
      joints.velocity = {0, 0, nullptr, false};  // the seam carries positions
      joints.effort = {0, 0, nullptr, false};
      if (views) dds_write(s.joints_writer, &joints);
      wrench.header.stamp = wire::Stamp(wall);
      wrench.wrench.force = {feedback.force.x(), feedback.force.y(), feedback.force.z()};
      wrench.wrench.torque = {0.0, 0.0, 0.0};  // the compensated torque does not cross the seam
      if (views) dds_write(s.wrench_writer, &wrench);
      pose.header.stamp = wire::Stamp(wall);
      pose.pose.position = {feedback.tool.p.x(), feedback.tool.p.y(), feedback.tool.p.z()};
      pose.pose.orientation = {0.0, 0.0, 0.0, 1.0};  // the tool's position is what the feedback carries
      if (views) dds_write(s.tool_writer, &pose);
      if (feedback.workpiece_version != s.last_workpiece_version) {
        s.last_workpiece_version = feedback.workpiece_version;
        const Eigen::Quaterniond r(feedback.X_BW.linear());
        const Eigen::Vector3d t = feedback.X_BW.translation();
        pose.pose.position = {t.x(), t.y(), t.z()};
        pose.pose.orientation = {r.x(), r.y(), r.z(), r.w()};
        dds_write(s.workpiece_writer, &pose);
      }
    }
  });

  // the receiver: takes what arrived, checks it, hands the newest to the loop
  m.receiver = std::thread([this] {
    Impl& s = *impl_;
    const dds_entity_t reader = role_ == Role::kCell ? s.command_reader : s.status_reader;
    avteleop_msgs_msg_dds__OperatorCommand_ command{};
    avteleop_msgs_msg_dds__CellStatus_ status{};
    avteleop_msgs_msg_dds__CloudChunk_ chunk{};
    void* samples[1] = {role_ == Role::kCell ? static_cast<void*>(&command) : static_cast<void*>(&status)};
    void* chunk_samples[1] = {&chunk};
    dds_sample_info_t info[1];
    dds_attach_t triggered[4];
    while (!s.quit.load(std::memory_order_acquire)) {
      dds_waitset_wait(s.waitset, triggered, 4, DDS_MSECS(100));
      if (s.options.security) ReportRefusals();
      while (s.cloud_reader && dds_take(s.cloud_reader, chunk_samples, info, 1, 1) > 0) {
        if (!info[0].valid_data) continue;
        const auto& p = chunk.points;
        const bool shaped = p.point_step == kPointStep && p.data._length == p.width * kPointStep && p.width <= kChunkPoints &&
                            chunk.count > 0 && chunk.index < chunk.count && p.fields._length == 4;
        if (!shaped) {
          stats_.rejected.fetch_add(1, std::memory_order_relaxed);
          s.last_rejection.store("a cloud chunk is not 8 bytes a point, at most 1024 points", std::memory_order_relaxed);
          continue;
        }
        if (chunk.cloud != s.gathering_cloud || chunk.index != s.gathering_next) {
          if (s.gathering_count > 0 && s.gathering_next < s.gathering_count) {  // the last cloud lost a chunk
            chunks_lost_.fetch_add(s.gathering_count - s.gathering_next, std::memory_order_relaxed);
          }
          s.gathering.clear();
          s.gathering_cloud = chunk.cloud;
          s.gathering_count = chunk.count;
          s.gathering_next = 0;
          if (chunk.index != 0) {  // joined in the middle of a cloud: wait for the next one
            s.gathering_count = 0;
            continue;
          }
        }
        const size_t at = s.gathering.size();
        s.gathering.resize(at + static_cast<size_t>(p.width) * 4);
        for (uint32_t i = 0; i < p.width; ++i) {  // back to metres
          int16_t xyz[3];
          uint16_t d;
          std::memcpy(xyz, p.data._buffer + i * kPointStep, sizeof xyz);
          std::memcpy(&d, p.data._buffer + i * kPointStep + 6, sizeof d);
          float* out = s.gathering.data() + at + 4 * i;
          for (int k = 0; k < 3; ++k) out[k] = 0.001f * static_cast<float>(xyz[k]);
          out[3] = 1e-4f * static_cast<float>(d);
        }
        ++s.gathering_next;
        if (s.gathering_next == s.gathering_count) {
          std::lock_guard<std::mutex> lock(s.cloud_mutex);
          s.latest_cloud.swap(s.gathering);
          s.have_cloud = true;
          clouds_.fetch_add(1, std::memory_order_relaxed);
          s.gathering.clear();
          s.gathering_count = 0;
        }
      }
      while (dds_take(reader, samples, info, 1, 1) > 0) {
        if (!info[0].valid_data) continue;
        const uint64_t session = role_ == Role::kCell ? command.session : status.session;
        const uint64_t counter = role_ == Role::kCell ? command.counter : status.counter;
        if (!s.any || session != s.peer) {  // the other site, first seen or restarted
          s.any = true;
          s.peer = session;
          s.newest = counter;
          stats_.peer_sessions.fetch_add(1, std::memory_order_relaxed);
          peer_session_.store(session, std::memory_order_relaxed);
          // a restarted station counts its requests from 0 again: continue the counts the robot
          // site has seen (a restart must neither repeat nor undo an abort)
          s.offset_aborts = s.last_aborts;
          s.offset_resets = s.last_resets;
          s.offset_reregisters = s.last_reregisters;
        } else if (counter <= s.newest) {
          stats_.out_of_order.fetch_add(1, std::memory_order_relaxed);
          continue;
        } else {
          s.newest = counter;
        }
        const char* why = nullptr;
        {
          const double delay = WallNow() - StampSeconds(role_ == Role::kCell ? command.header.stamp : status.header.stamp);
          s.RecordDelay(delay);
          // the queueing delay: above the least delay of the last ~2 s (clock offsets cancel); the
          // largest of the last 50 messages is what the station reports
          if (delay < s.base_delay || s.base_age > 1000) {
            s.base_delay = delay;
            s.base_age = 0;
          }
          ++s.base_age;
          const double queue = std::max(0.0, delay - s.base_delay);
          s.queue_window = std::max(s.queue_window, queue);
          if (++s.queue_samples >= 50) {
            s.queue_us.store(static_cast<uint32_t>(std::min(4e9, s.queue_window * 1e6)), std::memory_order_relaxed);
            s.queue_window = 0.0;
            s.queue_samples = 0;
          }
        }
        if (role_ == Role::kCell) {
          InCommand in;
          if (!wire::FromWire(command, &in.command, &why)) {
            stats_.rejected.fetch_add(1, std::memory_order_relaxed);
            s.last_rejection.store(why, std::memory_order_relaxed);
            continue;
          }
          in.command.aborts += s.offset_aborts;
          in.command.resets += s.offset_resets;
          in.command.reregisters += s.offset_reregisters;
          s.last_aborts = in.command.aborts;
          s.last_resets = in.command.resets;
          s.last_reregisters = in.command.reregisters;
          in.arrival = Clock::now();
          s.in_commands.Push(in);
          s.peer_clouds.store(command.clouds_received, std::memory_order_relaxed);
          s.peer_chunks_lost.store(command.cloud_chunks_lost, std::memory_order_relaxed);
          s.peer_queue_us.store(command.status_queue_us, std::memory_order_relaxed);
        } else {
          InFeedback in;
          if (!wire::FromWire(status, &in.feedback, &why)) {
            stats_.rejected.fetch_add(1, std::memory_order_relaxed);
            s.last_rejection.store(why, std::memory_order_relaxed);
            continue;
          }
          in.arrival = Clock::now();
          s.in_feedback.Push(in);
        }
      }
      dds_subscription_matched_status_t matched{};
      if (dds_get_subscription_matched_status(reader, &matched) == DDS_RETCODE_OK) {
        stats_.peers_matched.store(static_cast<int>(matched.current_count), std::memory_order_relaxed);
      }
      dds_requested_deadline_missed_status_t missed{};
      if (dds_get_requested_deadline_missed_status(reader, &missed) == DDS_RETCODE_OK) {
        stats_.deadlines_missed.store(missed.total_count, std::memory_order_relaxed);
      }
    }
    // the samples' strings were allocated by DDS on take
    avteleop_msgs_msg_dds__OperatorCommand__free(&command, DDS_FREE_CONTENTS);
    avteleop_msgs_msg_dds__CellStatus__free(&status, DDS_FREE_CONTENTS);
    avteleop_msgs_msg_dds__CloudChunk__free(&chunk, DDS_FREE_CONTENTS);
  });
}

void DdsLink::ReportRefusals() {
  Impl& m = *impl_;
  std::vector<Refusal> fresh;
  {
    DdsLog& log = TheLog();
    std::lock_guard<std::mutex> lock(log.mutex);
    const uint64_t oldest = log.total - log.refusals.size();
    for (uint64_t i = std::max(m.log_read, oldest); i < log.total; ++i) fresh.push_back(log.refusals[static_cast<size_t>(i - oldest)]);
    m.log_read = log.total;
  }
  const auto say = [&](const std::string& line) {
    if (m.options.on_refusal) {
      m.options.on_refusal(line);
    } else {
      std::fprintf(stderr, "[avteleop] %s: %s\n", role_ == Role::kCell ? "cell" : "station", line.c_str());
    }
  };
  // a flood of participants (each a new GUID) is reported and counted up to a bound, then said once
  constexpr size_t kParticipants = 256;
  for (const Refusal& r : fresh) {
    if (r.who == m.guid_words) continue;                         // about this participant itself
    if (!r.local.empty() && r.local != m.guid_words) continue;  // another link of this process refused it
    if (!m.refused_participants.count(r.who)) {
      if (m.refused_participants.size() >= kParticipants) {
        if (!m.flood_said) say("DDS Security refused more participants than are listed: no more are reported or counted");
        m.flood_said = true;
        continue;
      }
      m.refused_participants.insert(r.who);
      stats_.refused.fetch_add(1, std::memory_order_relaxed);
    }
    if (!m.refusals_said.insert(r.who + "|" + r.what).second) continue;  // said already
    // what a remote participant chose (its certificate's subject, its topic's name) is shown as an
    // excerpt: no control character (a terminal escape) reaches the operator's console
    say(Excerpt("DDS Security refused participant " + r.who + ": " + r.what, 400));
  }
}

std::string DdsLink::guid_prefix() const { return impl_->guid_prefix; }

bool DdsLink::secured() const { return impl_->options.security.has_value(); }

DdsLink::~DdsLink() {
  Impl& m = *impl_;
  m.quit.store(true, std::memory_order_release);
  m.wake.release();
  if (m.guard > 0) dds_set_guardcondition(m.guard, true);
  if (m.sender.joinable()) m.sender.join();
  if (m.receiver.joinable()) m.receiver.join();
  if (m.participant > 0) dds_delete(m.participant);
}

std::string DdsLink::topic(const char* name) const { return "rt/" + impl_->options.name_space + "/" + name; }

void DdsLink::SendCommand(double, const cell::OperatorCommand& command) {
  if (role_ != Role::kStation) return;
  if (!impl_->out_commands.Push(command)) stats_.dropped.fetch_add(1, std::memory_order_relaxed);
  if (!impl_->pending.exchange(true, std::memory_order_acq_rel)) impl_->wake.release();
}

void DdsLink::SendFeedback(double, const cell::CellFeedback& feedback) {
  if (role_ != Role::kCell) return;
  Impl& m = *impl_;
  if (!m.out_feedback.Push(feedback)) stats_.dropped.fetch_add(1, std::memory_order_relaxed);
  if (!m.pending.exchange(true, std::memory_order_acq_rel)) m.wake.release();
}

namespace {

// The newest item the receiver thread handed over, and when it took it on the loop's clock (`now_s`
// is the loop's time now); false: none since the last call.
template <typename In>
bool TakeNewest(SpscRing<In>& ring, double now_s, In* in, double* arrived) {
  bool got = false;
  while (ring.Pop(in)) got = true;
  if (got) *arrived = now_s - std::chrono::duration<double>(Clock::now() - in->arrival).count();
  return got;
}

}  // namespace

bool DdsLink::ReceiveCommand(double now_s, cell::OperatorCommand* command) {
  InCommand in;
  double arrived = 0.0;
  if (role_ != Role::kCell || !TakeNewest(impl_->in_commands, now_s, &in, &arrived)) return false;
  // onto this site's clock: sent when the receiver took it, the stylus reading as old as it was then
  *command = in.command;
  command->stamp_s = arrived;
  command->stylus_stamp_s = arrived - (in.command.stamp_s - in.command.stylus_stamp_s);
  stats_.received.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool DdsLink::ReceiveFeedback(double now_s, cell::CellFeedback* feedback) {
  InFeedback in;
  double arrived = 0.0;
  if (role_ != Role::kStation || !TakeNewest(impl_->in_feedback, now_s, &in, &arrived)) return false;
  *feedback = in.feedback;
  feedback->stamp_s = arrived;
  feedback->tool.stamp_s = arrived - (in.feedback.stamp_s - in.feedback.tool.stamp_s);
  stats_.received.fetch_add(1, std::memory_order_relaxed);
  return true;
}

size_t DdsLink::PublishCloud(const float* xyzd, size_t points, double rate_hz) {
  Impl& m = *impl_;
  if (role_ != Role::kCell || points == 0 || !(rate_hz > 0.0)) return 0;
  // the budget: bits per second over the clouds' rate, 8 bytes a point (the chunks' headers, ~150
  // bytes per 1024 points, are within the margin a budget below the link's capacity leaves)
  // adapted to what the link carries, from what the station reports: chunks lost, or its statuses
  // queueing behind the cloud (> 4 ms above their least delay), cut the next cloud to 70 % of the
  // last; a quiet link (< 1.5 ms, nothing lost) lets it grow by 25 % a cloud, up to the budget. The
  // first cloud has at most 2048 points (a link's capacity is learnt, not assumed)
  const size_t budget = static_cast<size_t>(m.options.cloud_bits_per_s / 8.0 / rate_hz / kPointStep);
  const uint32_t lost = m.peer_chunks_lost.load(std::memory_order_relaxed);
  const uint32_t got = m.peer_clouds.load(std::memory_order_relaxed);
  const uint32_t queue_us = m.peer_queue_us.load(std::memory_order_relaxed);
  if (m.last_keep > 0) {
    if (lost != m.seen_chunks_lost || queue_us > 4000) {
      m.cloud_limit = std::max<size_t>(200, m.last_keep * 7 / 10);
    } else if (queue_us < 1500 && got != m.seen_clouds && m.cloud_limit < budget) {
      m.cloud_limit = std::max(m.cloud_limit, m.last_keep) * 5 / 4;
    }
  }
  m.seen_chunks_lost = lost;
  m.seen_clouds = got;
  const size_t keep = std::max<size_t>(1, std::min({points, budget, m.cloud_limit}));
  m.last_keep = keep;
  const double stride = static_cast<double>(points) / static_cast<double>(keep);
  const auto chunks = static_cast<uint16_t>(std::min<size_t>(65535, (keep + kChunkPoints - 1) / kChunkPoints));
  // spread over 80 % of the camera's period
  const auto spacing = std::chrono::duration<double>(0.8 / rate_hz / chunks);
  const auto start = Clock::now();
  ++m.cloud_counter;
  const double wall = WallNow();
  size_t sent = 0;
  for (uint16_t c = 0; c < chunks; ++c) {
    const size_t first = static_cast<size_t>(c) * kChunkPoints;
    const size_t n = std::min<size_t>(kChunkPoints, keep - first);
    for (size_t i = 0; i < n; ++i) {
      const size_t from = std::min(points - 1, static_cast<size_t>(static_cast<double>(first + i) * stride));
      const float* p = xyzd + 4 * from;
      const int16_t xyz[3] = {Millimetres(p[0]), Millimetres(p[1]), Millimetres(p[2])};
      const uint16_t d = TenthsOfMillimetre(p[3]);
      std::memcpy(m.chunk_bytes.data() + i * kPointStep, xyz, sizeof xyz);
      std::memcpy(m.chunk_bytes.data() + i * kPointStep + 6, &d, sizeof d);
    }
    m.chunk.cloud = m.cloud_counter;
    m.chunk.index = c;
    m.chunk.count = chunks;
    m.chunk.total_points = static_cast<uint32_t>(keep);
    m.chunk.camera_points = static_cast<uint32_t>(std::min<size_t>(points, UINT32_MAX));
    m.chunk.points.header.stamp = wire::Stamp(wall);
    m.chunk.points.width = static_cast<uint32_t>(n);
    m.chunk.points.row_step = static_cast<uint32_t>(n) * kPointStep;
    m.chunk.points.data = {static_cast<uint32_t>(n * kPointStep), static_cast<uint32_t>(n * kPointStep),
                           m.chunk_bytes.data(), false};
    if (dds_write(m.cloud_writer, &m.chunk) >= 0) sent += n;
    if (m.quit.load(std::memory_order_acquire)) break;
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(spacing * (c + 1)));
  }
  return sent;
}

bool DdsLink::TakeCloud(std::vector<float>* xyzd) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.cloud_mutex);
  if (!m.have_cloud) return false;
  xyzd->swap(m.latest_cloud);
  m.have_cloud = false;
  return true;
}

DelayFigures DdsLink::delays() const {
  std::vector<double> d;
  {
    std::lock_guard<std::mutex> lock(impl_->delay_mutex);
    const size_t n = std::min(impl_->delay_count, impl_->delays.size());
    d.assign(impl_->delays.begin(), impl_->delays.begin() + static_cast<std::ptrdiff_t>(n));
  }
  DelayFigures f;
  if (d.empty()) return f;
  std::sort(d.begin(), d.end());
  f.samples = d.size();
  f.p50_s = d[d.size() / 2];
  f.p99_s = d[std::min(d.size() - 1, d.size() * 99 / 100)];
  f.max_s = d.back();
  return f;
}

const char* DdsLink::last_rejection() const { return impl_->last_rejection.load(std::memory_order_relaxed); }

DdsLinkStats DdsLink::stats() const {
  DdsLinkStats s;
  s.sent = stats_.sent.load();
  s.received = stats_.received.load();
  s.rejected = stats_.rejected.load();
  s.out_of_order = stats_.out_of_order.load();
  s.dropped = stats_.dropped.load();
  s.deadlines_missed = stats_.deadlines_missed.load();
  s.peer_sessions = stats_.peer_sessions.load();
  s.refused = stats_.refused.load();
  s.peers_matched = stats_.peers_matched.load();
  return s;
}

}  // namespace avt::link
