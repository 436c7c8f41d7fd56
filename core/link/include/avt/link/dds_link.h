// The seam between the two sites on a network: the cell::Link of a two-program run, on Eclipse
// Cyclone DDS, with ROS 2's conventions on the wire (docs/DEPLOYMENT.md, "The link").
//
//   topic (DDS name)                 type                                       from     QoS
//   rt/avteleop/operator_command     avteleop_msgs::msg::dds_::OperatorCommand_ station  best effort, keep last 1, deadline
//   rt/avteleop/cell_status          avteleop_msgs::msg::dds_::CellStatus_      cell     best effort, keep last 1, deadline
//   rt/avteleop/joint_states         sensor_msgs::msg::dds_::JointState_        cell     best effort, keep last 1
//   rt/avteleop/wrench               geometry_msgs::msg::dds_::WrenchStamped_   cell     best effort, keep last 1
//   rt/avteleop/tool_pose            geometry_msgs::msg::dds_::PoseStamped_     cell     best effort, keep last 1
//   rt/avteleop/workpiece_pose       geometry_msgs::msg::dds_::PoseStamped_     cell     reliable, transient local, keep last 1
//   rt/avteleop/cloud                sensor_msgs::msg::dds_::PointCloud2_       cell     best effort, keep last 8
//
// The ROS 2 views (joint_states, wrench, tool_pose) go out at most at 100 Hz; the status at every
// period of the cell (the station's Eq. (10) needs it). The cameras' cloud is paced: decimated to
// a bit rate (`cloud_bits_per_s`), quantised (int16 mm, the distance in uint16 0.1 mm: 8 bytes a
// point) and sent in chunks of at most 1024 points spread over the
// camera's period, so a cloud never queues in front of the state on a slow link.
//
// Best effort for what is superseded every period (a late sample is worse than none: the next one
// is 10 ms behind it); reliable and transient-local for the workpiece pose, which changes rarely
// and a station that joins late must still get.
//
// The site's loop never calls DDS: Send* copies the message into a lock-free ring and wakes the
// link's sender thread (a semaphore), Receive* takes what the receiver thread put in the other
// ring. Both are allocation-free and lock-free; DDS (which allocates and locks) runs on the link's
// two threads only.
//
// Clocks: each site stamps with its own clock, and two machines' clocks are not the same. On
// arrival a message's stamps are put on the receiver's clock: its send stamp becomes the time the
// receiver thread took it (the transport's delay, under 1 ms on a LAN, counted as none), the other
// stamps keep their age relative to it. A stale or silent link is what the receiving site's
// watchdogs see, exactly as on the in-process link.
//
// What comes off the network is checked before a site sees it: a message with a non-finite number,
// a state or joint count out of range, or a speed factor outside (0, 1] is dropped and counted
// (stats().rejected), as is one older than the newest taken (reordered, or duplicated).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "avt/cell/link.h"
#include "avt/link/security.h"

namespace avt::link {

enum class Role { kCell, kStation };

struct DdsLinkOptions {
  int domain = 0;
  // The network interface DDS uses. "lo" (the default): this machine only — nothing leaves it,
  // discovery by unicast to `peers`. Two machines: the interface that faces the other site.
  std::string interface = "lo";
  // Unicast discovery: the other site's addresses (default on "lo": 127.0.0.1). Empty on another
  // interface: multicast discovery.
  std::vector<std::string> peers;
  // The DDS deadline of the stream this site reads (s; 0: none): the command at the cell, the
  // status at the station. Missed deadlines are counted (stats().deadlines_missed); the robot
  // site's own watchdog decides the stop, as on the in-process link.
  double deadline_s = 0.0;
  // The joints' names (the cell: JointState's `name`), at most 7.
  std::vector<std::string> joint_names;
  // Where the topics live: "rt/" + this + "/name" (ROS 2: the namespace "/avteleop").
  std::string name_space = "avteleop";
  // The file the options came from (the cell), for messages.
  std::string source;
  // The cameras' cloud: at most this many bits per second on the wire ([link] cloud_mbps).
  double cloud_bits_per_s = 16e6;
  // DDS Security (security.h, docs/DEPLOYMENT.md): this participant's credentials, checked
  // before DDS starts (CheckCredentials: a refusal names the file and the check). None: a plain
  // link, on which anyone who reaches the network can publish the operator's command. One
  // identity per process and domain (Cyclone DDS 0.10).
  std::optional<SecurityFiles> security;
  // Where a participant DDS Security refused is reported, once per participant (not
  // authenticated, a certificate of another CA, an endpoint its permissions do not allow): the
  // link's receiver thread calls it; unset: printed to stderr.
  std::function<void(const std::string&)> on_refusal;
};

// One-way delays of the stream this site reads, from the sender's wall clock (the message's
// header stamp) to the receiver thread taking it: meaningful when the two clocks agree (one
// machine, or machines synchronised by NTP/PTP). Over the last 4096 messages.
struct DelayFigures {
  size_t samples = 0;
  double p50_s = 0.0, p99_s = 0.0, max_s = 0.0;
};

// Read from any thread.
struct DdsLinkStats {
  uint64_t sent = 0;             // messages written (the commands or the statuses)
  uint64_t received = 0;         // messages taken and handed to the site
  uint64_t rejected = 0;         // dropped on arrival: a bad value (see above)
  uint64_t out_of_order = 0;     // dropped on arrival: older than the newest of its session
  uint64_t dropped = 0;          // dropped between the loop and the link's threads (a full ring)
  uint64_t deadlines_missed = 0; // the DDS deadline of the stream this site reads
  uint64_t peer_sessions = 0;    // the other site's runs seen (a restart makes it 2)
  int peers_matched = 0;         // writers of the stream this site reads, now
  uint64_t refused = 0;          // participants DDS Security refused (each counted once)
};

// The QoS properties ("dds.sec.*") that give a Cyclone DDS participant these credentials with
// the builtin plugins of this machine's Cyclone DDS (found beside its library): what DdsLink sets
// when `DdsLinkOptions::security` is there.
std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& files);

class DdsLink final : public cell::Link {
 public:
  // Creates the participant, the topics, readers and writers, and starts the link's threads.
  // Throws avt::ConfigError naming `source` and the option when DDS refuses (no such interface,
  // a bad domain).
  DdsLink(Role role, const DdsLinkOptions& options);
  ~DdsLink() override;
  DdsLink(const DdsLink&) = delete;
  DdsLink& operator=(const DdsLink&) = delete;

  // cell::Link — the station sends commands and receives feedback, the cell the other way round;
  // the calls of the other role do nothing (and Receive* returns false). [the site's loop]
  void SendCommand(double now_s, const cell::OperatorCommand& command) override;
  bool ReceiveCommand(double now_s, cell::OperatorCommand* command) override;
  void SendFeedback(double now_s, const cell::CellFeedback& feedback) override;
  bool ReceiveFeedback(double now_s, cell::CellFeedback* feedback) override;

  // True when a writer of the stream this site reads is matched (the other site is up).
  bool peer_present() const { return stats_.peers_matched.load(std::memory_order_relaxed) > 0; }
  // The other site's session: nonzero once a message came; it changes when the other site restarts.
  uint64_t peer_session() const { return peer_session_.load(std::memory_order_relaxed); }
  uint64_t session() const { return session_; }
  DdsLinkStats stats() const;
  DelayFigures delays() const;

  // The cameras' cloud (the cell), 4 floats per point: x, y, z (m, B) and the distance to the
  // modelled surfaces (m). Decimated evenly to fit `cloud_bits_per_s` at `rate_hz` (the clouds'
  // rate) — and less when the station reports lost chunks or its statuses queueing behind the
  // cloud (the next cloud 30 % smaller; 25 % larger per quiet cloud, from 2048 points at the
  // start) — published in chunks
  // paced over 80 % of 1 / rate_hz: this call takes that long, on a thread of its own (never the
  // loop's). Returns the points sent.
  size_t PublishCloud(const float* xyzd, size_t points, double rate_hz);
  // The station: the newest whole cloud since the last call (its chunks gathered); false: none.
  // [one thread]
  bool TakeCloud(std::vector<float>* xyzd);
  // Clouds and points the station took whole; chunks lost on the way (their cloud is dropped).
  uint64_t clouds_received() const { return clouds_.load(); }
  uint64_t cloud_chunks_lost() const { return chunks_lost_.load(); }
  // Why the last rejected message was rejected (a field; null: none was).
  const char* last_rejection() const;
  Role role() const { return role_; }
  // The DDS topic name of a stream ("joint_states" -> "rt/avteleop/joint_states").
  std::string topic(const char* name) const;
  bool secured() const;
  // This participant's GUID prefix (12 bytes as 24 hex digits): what its RTPS messages carry.
  std::string guid_prefix() const;

 private:
  struct Impl;
  void ReportRefusals();  // the receiver thread
  struct AtomicStats {
    std::atomic<uint64_t> sent{0}, received{0}, rejected{0}, out_of_order{0}, dropped{0}, deadlines_missed{0},
        peer_sessions{0}, refused{0};
    std::atomic<int> peers_matched{0};
  };
  Role role_;
  uint64_t session_;
  AtomicStats stats_;
  std::atomic<uint64_t> peer_session_{0};
  std::atomic<uint64_t> clouds_{0}, chunks_lost_{0};
  std::unique_ptr<Impl> impl_;
};

}  // namespace avt::link
