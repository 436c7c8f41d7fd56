// The two sites as two programs (docs/DEPLOYMENT.md): `avteleop cell` runs the robot's site (the
// devices, the controller, the supervisor, vision; headless) and `avteleop station` the
// operator's (the stylus, Eq. (10), the scripted operator), joined by the DDS link (core/link).
// Built when Cyclone DDS is there (AVT_HAVE_DDS).
#pragma once

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "avt/app/cell_run.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/link/dds_link.h"

namespace avt::app {

// What the command line may override of the cell's [link].
struct LinkOverrides {
  int domain = -1;         // < 0: the cell's
  std::string interface;   // empty: the cell's
  std::vector<std::string> peers;  // empty: the cell's
  double cloud_mbps = -1.0;        // < 0: the cell's
  std::string security;            // a credentials folder, or "off"; empty: the cell's [link] security
};

// The DDS link's options of a site from the cell's [link] and the command line's overrides: the
// site's credentials in [link] security's folder (cell/ or station/), or a plain link — on "lo"
// only unless security is "off" said explicitly. Throws avt::ConfigError naming the file and
// field; CheckCredentials' errors name the credential's file.
link::DdsLinkOptions SiteLinkOptions(const config::CellConfig& cell, const LinkOverrides& overrides, link::Role role);

// The warning a plain link prints at start, loud (several lines, stderr); empty when secured.
std::string PlainLinkWarning(const link::DdsLinkOptions& options);

struct SiteRunOptions {
  double duration_s = 60.0;  // s of wall time once the other site is there
  double wait_s = 60.0;      // s to wait for the other site before giving up (exit 1)
  LinkOverrides link;
  const volatile std::sig_atomic_t* stop_signal = nullptr;
  // the station's side recorded as MCAP (`avteleop station --record F.mcap`, docs/RECORDING.md):
  // each cell status as the station took it, with the operator's stylus, deadman and haptic force
  std::filesystem::path record_file;
  std::string record_compression = "zstd";
  std::vector<std::filesystem::path> record_attachments;  // empty: the cell's file
};

// The robot's site: RunCell with the operator's commands from the network, after the station is
// there. Throws std::runtime_error when no station appeared within `wait_s`.
CellRunSummary RunCellSite(const config::CellConfig& cell, CellRunOptions options, const SiteRunOptions& site,
                           const std::filesystem::path& log_file);

struct StationRunSummary {
  double wall_s = 0.0;             // s of the station's loop
  uint64_t commands_sent = 0;
  uint64_t statuses_received = 0;
  uint64_t statuses_rejected = 0;  // dropped on arrival: a bad value
  int cell_restarts = 0;           // the cell's session changed during the run
  int silences = 0;                // times the cell went silent for longer than [link] timeout
  double longest_silence_s = 0.0;
  double max_haptic_n = 0.0;
  int stopped_by_signal = 0;
  // the cell's statuses' one-way delay (the cell's wall clock to the station's: one machine, or
  // clocks synchronised)
  link::DelayFigures status_delay;
  uint64_t clouds = 0, cloud_points = 0, cloud_chunks_lost = 0;  // the cameras' cloud received whole
  std::string record_summary, record_error;  // the station's recording (empty: none)
};

// The operator's site: the scenario's scripted operator at the stylus (headless), or a person at
// the desktop (`live`, written by the GUI: `avteleop gui --station`); the cell's haptic device, if
// any, runs here. `on_period`: what the cell looks like, from its status, once per new status (the
// GUI's frame; on the station's loop: keep it short). `live->stop` ends the run.
StationRunSummary RunStation(const config::CellConfig& cell, const config::OperatorScript* script,
                             const SiteRunOptions& site, LiveOperator* live = nullptr,
                             const std::function<void(const CellFrameState&)>& on_period = {},
                             CloudExchange* cloud_out = nullptr);

}  // namespace avt::app
