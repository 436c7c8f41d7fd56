// A ROS 2-style peer on eProsima Fast DDS (Debian's libfastrtps 2.9, ROS 2's default middleware),
// written without any of avteleop's code: its own CDR (XCDR1, little-endian) for the three types
// it uses, the types named as ROS 2 names them. It shows that a ROS 2 node — `ros2 topic echo`,
// RViz, Foxglove's ROS 2 bridge — reads the cell, and that a command from another DDS reaches it.
//
//   fastdds_peer --domain N --for S --out FILE.csv [--move DX] [--credentials DIR SITE]
//
// Subscribes to rt/avteleop/joint_states (sensor_msgs::msg::dds_::JointState_) and
// rt/avteleop/tool_pose (geometry_msgs::msg::dds_::PoseStamped_); writes every joint state it
// decodes to FILE.csv (stamp, names, positions). With --move: the station's part — publishes
// rt/avteleop/operator_command (avteleop_msgs::msg::dds_::OperatorCommand_) at 500 Hz: the
// stylus at the tool as the tool pose says, the deadman released for 1 s, then pressed, the
// stylus moved DX along x over 2 s and held there. Loopback only (UDPv4 on 127.0.0.1; Cyclone's
// unicast discovery ports as initial peers). --credentials: Fast DDS's own DDS Security (its
// builtin PKI-DH, Access-Permissions and AES-GCM-GMAC plugins) with SITE's files in a folder of
// `avteleop security init` — a viewer's, say: what a secured ROS 2 node (SROS2) would hold.
// Exit 0 when it decoded at least one joint state.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

// ---- CDR, XCDR1 little-endian: alignment relative to the payload after its 4-byte header ----
class CdrOut {
 public:
  CdrOut() { bytes_ = {0x00, 0x01, 0x00, 0x00}; }  // CDR_LE
  void Align(size_t n) {
    while ((bytes_.size() - 4) % n) bytes_.push_back(0);
  }
  template <typename T>
  void Put(T v) {
    Align(sizeof(T));
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void String(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

class CdrIn {
 public:
  explicit CdrIn(const std::vector<uint8_t>& b) : b_(b), at_(4) {
    ok_ = b.size() >= 4 && b[0] == 0x00 && b[1] == 0x01;  // CDR_LE only (what every ROS 2 middleware writes)
  }
  template <typename T>
  T Get() {
    while ((at_ - 4) % sizeof(T)) ++at_;
    T v{};
    if (at_ + sizeof(T) > b_.size()) {
      ok_ = false;
      return v;
    }
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string String() {
    const uint32_t n = Get<uint32_t>();
    if (!ok_ || n == 0 || at_ + n > b_.size()) {
      ok_ = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(b_.data() + at_), n - 1);
    at_ += n;
    return s;
  }
  bool ok() const { return ok_; }

 private:
  const std::vector<uint8_t>& b_;
  size_t at_;
  bool ok_;
};

// A type whose sample is its serialised bytes (the CDR above does the rest)
class RawType : public TopicDataType {
 public:
  explicit RawType(const char* name) {
    setName(name);
    m_typeSize = 64 * 1024;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& b = *static_cast<std::vector<uint8_t>*>(data);
    if (b.size() > payload->max_size) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<uint32_t>(b.size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto& b = *static_cast<std::vector<uint8_t>*>(data);
    b.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<std::vector<uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

struct Received {
  std::mutex mutex;
  FILE* out = nullptr;
  std::atomic<int> joint_states{0}, poses{0}, bad{0};
  double tool[3] = {0, 0, 0};
  std::atomic<bool> have_tool{false};
};

class JointStates : public DataReaderListener {
 public:
  explicit JointStates(Received* r) : r_(r) {}
  void on_data_available(DataReader* reader) override {
    std::vector<uint8_t> b;
    SampleInfo info;
    while (reader->take_next_sample(&b, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      CdrIn in(b);
      const int32_t sec = in.Get<int32_t>();
      const uint32_t nanosec = in.Get<uint32_t>();
      const std::string frame = in.String();
      const uint32_t n = in.Get<uint32_t>();
      std::vector<std::string> names;
      for (uint32_t i = 0; i < n && i < 64 && in.ok(); ++i) names.push_back(in.String());
      const uint32_t m = in.Get<uint32_t>();
      std::vector<double> position;
      for (uint32_t i = 0; i < m && i < 64 && in.ok(); ++i) position.push_back(in.Get<double>());
      if (!in.ok() || m != n) {
        ++r_->bad;
        continue;
      }
      std::lock_guard<std::mutex> lock(r_->mutex);
      std::fprintf(r_->out, "%d.%09u,%s", sec, nanosec, frame.c_str());
      for (uint32_t i = 0; i < n; ++i) std::fprintf(r_->out, ",%s=%.17g", names[i].c_str(), position[i]);
      std::fprintf(r_->out, "\n");
      ++r_->joint_states;
    }
  }

 private:
  Received* r_;
};

class ToolPoses : public DataReaderListener {
 public:
  explicit ToolPoses(Received* r) : r_(r) {}
  void on_data_available(DataReader* reader) override {
    std::vector<uint8_t> b;
    SampleInfo info;
    while (reader->take_next_sample(&b, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      CdrIn in(b);
      in.Get<int32_t>();
      in.Get<uint32_t>();
      in.String();
      const double x = in.Get<double>(), y = in.Get<double>(), z = in.Get<double>();
      if (!in.ok()) {
        ++r_->bad;
        continue;
      }
      std::lock_guard<std::mutex> lock(r_->mutex);
      r_->tool[0] = x;
      r_->tool[1] = y;
      r_->tool[2] = z;
      r_->have_tool = true;
      ++r_->poses;
    }
  }

 private:
  Received* r_;
};

// avteleop_msgs/msg/OperatorCommand (core/link/avteleop_msgs/msg/OperatorCommand.msg), by hand
std::vector<uint8_t> Command(uint64_t session, uint64_t counter, double t, const double stylus[3], bool deadman) {
  const double wall = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  CdrOut o;
  o.Put<int32_t>(static_cast<int32_t>(std::floor(wall)));
  o.Put<uint32_t>(static_cast<uint32_t>((wall - std::floor(wall)) * 1e9));
  o.String("base_link");
  o.Put<uint64_t>(session);
  o.Put<uint64_t>(counter);
  o.Put<double>(t);            // stamp_s
  o.Put<uint8_t>(1);           // stylus_read
  o.Put<uint8_t>(1);           // stylus_finite
  o.Put<double>(t);            // stylus_stamp_s
  for (int i = 0; i < 3; ++i) o.Put<double>(stylus[i]);
  o.Put<uint8_t>(deadman ? 1 : 0);
  o.Put<double>(1.0);          // speed_factor
  for (int i = 0; i < 6; ++i) o.Put<uint32_t>(0);  // aborts, resets, reregisters, clouds_received, chunks lost, queue
  return o.bytes();
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  double duration = 10.0, move = 0.0;
  bool station = false;
  std::string out = "fastdds_peer.csv", credentials, site;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--credentials" && i + 2 < argc) {
      credentials = argv[i + 1];
      site = argv[i + 2];
      ++i;
    } else if (a == "--domain") domain = std::atoi(argv[i + 1]);
    else if (a == "--for") duration = std::atof(argv[i + 1]);
    else if (a == "--out") out = argv[i + 1];
    else if (a == "--move") {
      move = std::atof(argv[i + 1]);
      station = true;
    } else {
      std::fprintf(stderr, "usage: fastdds_peer --domain N --for S --out FILE.csv [--move DX] [--credentials DIR SITE]\n");
      return 2;
    }
  }
  Received received;
  received.out = std::fopen(out.c_str(), "w");
  if (!received.out) return 2;

  DomainParticipantQos pq;
  pq.name("fastdds_peer");
  pq.transport().use_builtin_transports = false;  // UDPv4 on loopback only: no shared memory
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().user_transports.push_back(udp);
  // Cyclone's unicast discovery ports on this machine: 7410 + 250 d + 2 i
  for (int i = 0; i < 8; ++i) {
    eprosima::fastrtps::rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    peer.port = static_cast<uint32_t>(7410 + 250 * domain + 2 * i);
    pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
  if (!credentials.empty()) {
    const auto file = [&](const std::string& f) { return "file://" + credentials + "/" + f; };  // Fast DDS: file://PATH
    auto& p = pq.properties().properties();
    p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca.pem"));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(site + "/identity.pem"));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(site + "/identity.key"));
    p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca.pem"));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(site + "/permissions.p7s"));
    p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  DomainParticipant* participant = DomainParticipantFactory::get_instance()->create_participant(domain, pq);
  if (!participant) {
    std::fprintf(stderr, "fastdds_peer: no participant\n");
    return 1;
  }
  TypeSupport joint_type(new RawType("sensor_msgs::msg::dds_::JointState_"));
  TypeSupport pose_type(new RawType("geometry_msgs::msg::dds_::PoseStamped_"));
  TypeSupport command_type(new RawType("avteleop_msgs::msg::dds_::OperatorCommand_"));
  joint_type.register_type(participant);
  pose_type.register_type(participant);
  command_type.register_type(participant);
  Topic* joints = participant->create_topic("rt/avteleop/joint_states", joint_type.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* poses = participant->create_topic("rt/avteleop/tool_pose", pose_type.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* commands = participant->create_topic("rt/avteleop/operator_command", command_type.get_type_name(), TOPIC_QOS_DEFAULT);
  Subscriber* subscriber = participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  DataReaderQos rq;
  rq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  rq.history().kind = KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 64;
  JointStates joint_listener(&received);
  ToolPoses pose_listener(&received);
  subscriber->create_datareader(joints, rq, &joint_listener);
  subscriber->create_datareader(poses, rq, &pose_listener);
  DataWriter* writer = nullptr;
  if (station) {
    Publisher* publisher = participant->create_publisher(PUBLISHER_QOS_DEFAULT);
    DataWriterQos wq;
    wq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    wq.history().kind = KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 1;
    wq.deadline().period = eprosima::fastrtps::Duration_t(0.05);  // what the cell requests ([link] timeout)
    writer = publisher->create_datawriter(commands, wq);
    // with a viewer's credentials Fast DDS's own access control refuses it the writer
    if (!writer) std::printf("fastdds_peer: no writer of rt/avteleop/operator_command: refused\n");
  }
  std::random_device random;
  const uint64_t session = (static_cast<uint64_t>(random()) << 32) | random() | 1;
  const auto t0 = std::chrono::steady_clock::now();
  double start[3] = {0, 0, 0}, engaged_at = -1.0;
  uint64_t counter = 0, written = 0;
  while (true) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t >= duration) break;
    if (writer && received.have_tool) {
      if (engaged_at < 0.0) {  // anchored at the tool as it is now
        std::lock_guard<std::mutex> lock(received.mutex);
        for (int i = 0; i < 3; ++i) start[i] = received.tool[i];
        engaged_at = t + 1.0;
      }
      const double s = std::clamp((t - engaged_at) / 2.0, 0.0, 1.0);
      const double stylus[3] = {start[0] + move * s, start[1], start[2]};
      std::vector<uint8_t> c = Command(session, ++counter, t, stylus, t >= engaged_at);
      if (writer->write(&c)) ++written;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  participant->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant);
  std::fclose(received.out);
  std::printf("fastdds_peer: %d joint states and %d tool poses decoded (%d malformed), %llu commands written, tool "
              "anchored at %.4f %.4f %.4f\n",
              received.joint_states.load(), received.poses.load(), received.bad.load(),
              static_cast<unsigned long long>(written), start[0], start[1], start[2]);
  return received.joint_states.load() > 0 ? 0 : 1;
}
