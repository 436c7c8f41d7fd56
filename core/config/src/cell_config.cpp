#include "avt/config/cell_config.h"

#include <algorithm>
#include <cstdlib>
#include <optional>

#include "avt/config/document.h"

#ifndef AVT_SOURCE_ASSETS_DIR
#error "AVT_SOURCE_ASSETS_DIR must be defined by the build"
#endif

namespace avt::config {

namespace {

Placement ReadPlacement(const Table& table) {
  Placement placement;
  placement.xyz = table.GetVec3("xyz", {0.0, 0.0, 0.0});
  placement.rpy = table.GetVec3("rpy", {0.0, 0.0, 0.0});
  return placement;
}

MeshObjectConfig ReadMeshObject(const Table& table) {
  MeshObjectConfig object;
  object.mesh = table.RequireExistingPath("mesh");
  object.X_BO = ReadPlacement(table);
  return object;
}

}  // namespace

CellConfig LoadCellConfig(const std::filesystem::path& file) {
  auto doc = Document::ParseFile(file);
  const Table root = doc->root();

  CellConfig cell;
  cell.source = file;
  cell.name = root.GetString("name", file.stem().string());

  const Table robot = root.RequireTable("robot");
  cell.robot.urdf = robot.RequireExistingPath("urdf");
  cell.robot.base_link = robot.RequireString("base_link");
  cell.robot.tip_link = robot.RequireString("tip_link");
  const int64_t joints = robot.GetInt("joints", 0);
  if (joints < 0 || joints > 7) robot.Fail("joints", "must be between 1 and 7 (or 0 for any)");
  cell.robot.joints = static_cast<int>(joints);
  if (robot.Has("home")) {
    cell.robot.home = robot.RequireNumbers("home");
    if (joints > 0 && static_cast<int64_t>(cell.robot.home.size()) != joints) {
      robot.Fail("home", "has " + std::to_string(cell.robot.home.size()) + " values for " +
                             std::to_string(joints) + " joints");
    }
  }

  if (auto packages = root.OptionalTable("packages")) {
    for (const std::string& name : packages->Keys()) {
      if (name.empty() || name.find('/') != std::string::npos) packages->Fail(name, "is not a package name");
      cell.robot.packages.emplace_back(name, packages->RequireExistingFolder(name));
    }
  }

  cell.workpiece = ReadMeshObject(root.RequireTable("workpiece"));
  if (auto table = root.OptionalTable("table")) cell.table = ReadMeshObject(*table);

  if (auto tool = root.OptionalTable("tool")) {
    ToolConfig t;
    t.sensor_link = tool->RequireString("sensor_link");
    t.mass = tool->RequireDouble("mass");
    if (t.mass < 0.0) tool->Fail("mass", "must be >= 0 kg");
    t.com = tool->GetVec3("com", t.com);
    t.tare_time = tool->GetDouble("tare_time", t.tare_time);
    if (!(t.tare_time >= 0.0)) tool->Fail("tare_time", "must be >= 0 s");
    cell.tool = t;
  }

  if (auto teleop = root.OptionalTable("teleop")) {
    TeleopConfig& t = cell.teleop;
    t.line = root.LineOf("teleop");
    t.scale = teleop->GetDouble("scale", t.scale);
    if (!(t.scale > 0.0 && t.scale <= 100.0)) teleop->Fail("scale", "must be in (0, 100]");
    t.device_rpy = teleop->GetVec3("device_rpy", t.device_rpy);
    if (teleop->Has("anchor")) {
      t.has_anchor = true;
      t.anchor = teleop->RequireVec3("anchor");
    }
    t.max_speed = teleop->GetDouble("max_speed", t.max_speed);
    if (!(t.max_speed > 0.0 && t.max_speed <= 2.0)) teleop->Fail("max_speed", "must be in (0, 2] m/s");
    t.speed_factor = teleop->GetDouble("speed_factor", t.speed_factor);
    if (!(t.speed_factor > 0.0 && t.speed_factor <= 1.0)) teleop->Fail("speed_factor", "must be in (0, 1]");
    t.zoom = teleop->GetDouble("zoom", t.zoom);
    if (!(t.zoom >= 0.1 && t.zoom <= 100.0)) teleop->Fail("zoom", "must be in [0.1, 100]");
    t.gains = teleop->GetVec3("gains", t.gains);
    if (!(t.gains[0] >= 0 && t.gains[1] >= 0 && t.gains[2] >= 0)) teleop->Fail("gains", "K_h, D_h, A_h must be >= 0");
    t.max_force = teleop->GetDouble("max_force", t.max_force);
    if (!(t.max_force > 0.0 && t.max_force <= 50.0)) teleop->Fail("max_force", "must be in (0, 50] N");
    t.wall_stiffness = teleop->GetDouble("wall_stiffness", t.wall_stiffness);
    if (!(t.wall_stiffness >= 0.0)) teleop->Fail("wall_stiffness", "must be >= 0 N/m");
    t.wall = teleop->GetBool("wall", t.wall);
    t.passivity = teleop->GetBool("passivity", t.passivity);
    t.link_delay = teleop->GetDouble("link_delay", t.link_delay);
    if (!(t.link_delay >= 0.0 && t.link_delay <= 1.0)) teleop->Fail("link_delay", "must be in [0, 1] s");
  }
  if (auto safety = root.OptionalTable("safety")) {
    SafetyConfig& s = cell.safety;
    s.line = root.LineOf("safety");
    s.engage_distance = safety->GetDouble("engage_distance", s.engage_distance);
    if (!(s.engage_distance > 0.0 && s.engage_distance <= 0.5)) safety->Fail("engage_distance", "must be in (0, 0.5] m");
    s.force_threshold = safety->GetDouble("force_threshold", s.force_threshold);
    if (!(s.force_threshold > 0.0)) safety->Fail("force_threshold", "must be > 0 N");
    s.retreat_epsilon = safety->GetDouble("retreat_epsilon", s.retreat_epsilon);
    if (!(s.retreat_epsilon >= 0.0 && s.retreat_epsilon <= 0.05)) safety->Fail("retreat_epsilon", "must be in [0, 0.05] m");
    s.release_ratio = safety->GetDouble("release_ratio", s.release_ratio);
    if (!(s.release_ratio > 0.0 && s.release_ratio <= 1.0)) safety->Fail("release_ratio", "must be in (0, 1]");
    s.watchdog_periods = safety->GetDouble("watchdog_periods", s.watchdog_periods);
    if (!(s.watchdog_periods >= 1.0 && s.watchdog_periods <= 100.0)) safety->Fail("watchdog_periods", "must be in [1, 100]");
    s.operator_link_period = safety->GetDouble("operator_link_period", s.operator_link_period);
    if (!(s.operator_link_period > 0.0 && s.operator_link_period <= 1.0)) safety->Fail("operator_link_period", "must be in (0, 1] s");
  }

  if (auto link = root.OptionalTable("link")) {
    LinkConfig& l = cell.link;
    l.line = root.LineOf("link");
    l.domain = static_cast<int>(link->GetInt("domain", l.domain));
    if (!(l.domain >= 0 && l.domain <= 232)) link->Fail("domain", "must be in [0, 232] (a DDS domain)");
    l.interface = link->GetString("interface", l.interface);
    if (l.interface.empty() || l.interface.size() > 15) link->Fail("interface", "must name a network interface (ip -br link)");
    l.peers = link->GetStrings("peers", {});
    l.timeout = link->GetDouble("timeout", l.timeout);
    if (!(l.timeout >= 0.002 && l.timeout <= 1.0)) link->Fail("timeout", "must be in [0.002, 1] s");
    l.cloud_mbps = link->GetDouble("cloud_mbps", l.cloud_mbps);
    if (!(l.cloud_mbps >= 0.0 && l.cloud_mbps <= 10000.0)) link->Fail("cloud_mbps", "must be in [0, 10000] Mbit/s");
    const std::string security = link->GetString("security", "");
    if (security == "off") {
      l.security_off = true;
    } else if (!security.empty()) {
      l.security = link->RequirePath("security");
    } else if (link->Has("security")) {
      link->Fail("security", "is a folder of credentials (avteleop security init DIR) or \"off\"");
    }
  }
  if (auto vision = root.OptionalTable("vision")) {
    VisionConfig& v = cell.vision;
    v.line = root.LineOf("vision");
    v.registration_cameras = vision->GetStrings("registration_cameras", {});
    v.register_at_start = vision->GetBool("register_at_start", v.register_at_start);
    v.refit_rms = vision->GetDouble("refit_rms", v.refit_rms);
    if (!(v.refit_rms > 0.0 && v.refit_rms <= 0.05)) vision->Fail("refit_rms", "must be in (0, 0.05] m");
    v.refit_frames = static_cast<int>(vision->GetInt("refit_frames", v.refit_frames));
    if (!(v.refit_frames >= 1 && v.refit_frames <= 100)) vision->Fail("refit_frames", "must be in [1, 100]");
    v.explained_distance = vision->GetDouble("explained_distance", v.explained_distance);
    if (!(v.explained_distance > 0.0 && v.explained_distance <= 0.5)) vision->Fail("explained_distance", "must be in (0, 0.5] m");
    v.intrusion_points = static_cast<int>(vision->GetInt("intrusion_points", v.intrusion_points));
    if (!(v.intrusion_points >= 1)) vision->Fail("intrusion_points", "must be >= 1");
    v.cloud_stride = static_cast<int>(vision->GetInt("cloud_stride", v.cloud_stride));
    if (!(v.cloud_stride >= 1 && v.cloud_stride <= 16)) vision->Fail("cloud_stride", "must be in [1, 16] px");
    v.display_stride = static_cast<int>(vision->GetInt("display_stride", v.display_stride));
    if (!(v.display_stride >= 0 && v.display_stride <= 16)) {
      vision->Fail("display_stride", "must be in [0, 16] px (0: the check's voxels)");
    }
    v.intrusion_stop = vision->GetBool("intrusion_stop", v.intrusion_stop);
    v.intrusion_clear_s = vision->GetDouble("intrusion_clear_s", v.intrusion_clear_s);
    if (!(v.intrusion_clear_s >= 0.0 && v.intrusion_clear_s <= 60.0)) vision->Fail("intrusion_clear_s", "must be in [0, 60] s");
  }

  if (auto plugins = root.OptionalTable("plugins")) {
    for (const std::string& name : plugins->TableKeys()) {
      const Table table = plugins->RequireTable(name);
      PluginConfig plugin;
      plugin.name = name;
      plugin.line = plugins->LineOf(name);
      plugin.plugin_id = table.RequireString("plugin");
      plugin.period_s = table.GetDouble("period", 0.01);
      if (!(plugin.period_s >= 1e-4 && plugin.period_s <= 10.0)) {
        table.Fail("period", "must be between 0.0001 and 10 s");
      }
      plugin.params = table.TakeOpaqueTable("params");
      cell.plugins.push_back(std::move(plugin));
    }
  }

  if (auto treatment = root.OptionalTable("treatment")) {
    TreatmentConfig& t = cell.treatment;
    t.line = root.LineOf("treatment");
    t.enabled = treatment->GetBool("enabled", t.enabled);
    t.pad_diameter = treatment->GetDouble("pad_diameter", t.pad_diameter);
    t.contact_force = treatment->GetDouble("contact_force", t.contact_force);
    t.reach = treatment->GetDouble("reach", t.reach);
    t.element_size = treatment->GetDouble("element_size", t.element_size);
    t.pass_gap = treatment->GetDouble("pass_gap", t.pass_gap);
    t.quantity = treatment->GetString("quantity", t.quantity);
    if (t.quantity != "force_time" && t.quantity != "dwell" && t.quantity != "passes") {
      treatment->Fail("quantity", "is '" + t.quantity + "': one of force_time, dwell, passes");
    }
    t.target = treatment->GetDouble("target", t.target);
    t.band = treatment->GetDouble("band", t.band);
    if (treatment->Has("area")) {
      std::optional<std::string> text;  // a string, or else the numbers
      try {
        text = treatment->RequireString("area");
      } catch (const ConfigError&) {
      }
      if (text) {
        if (*text != "automatic") treatment->Fail("area", "is '" + *text + "': x y z triples in B, or \"automatic\"");
        t.area_automatic = true;
      } else {
        const std::vector<double> v = treatment->RequireNumbers("area");
        if (v.size() % 3 != 0 || v.size() < 9) {
          treatment->Fail("area", "needs x y z triples of at least 3 points (has " + std::to_string(v.size()) + " numbers), or \"automatic\"");
        }
        for (size_t i = 0; i < v.size(); i += 3) t.area_B.push_back({v[i], v[i + 1], v[i + 2]});
      }
    }
  }
  if (cell.treatment.area_automatic) {  // the controller's automatic_path: x y z triples in B
    for (const PluginConfig& plugin : cell.plugins) {
      const auto* path = plugin.params.table ? plugin.params.table->get_as<toml::array>("automatic_path") : nullptr;
      if (!path) continue;
      std::vector<double> v;
      for (const toml::node& node : *path) {
        double x = 0.0;
        if (!ExactNumber(node, &x)) break;
        v.push_back(x);
      }
      if (v.size() == path->size() && v.size() % 3 == 0 && v.size() >= 9) {
        for (size_t i = 0; i < v.size(); i += 3) cell.treatment.area_B.push_back({v[i], v[i + 1], v[i + 2]});
      }
      break;
    }
    if (cell.treatment.area_B.empty()) {
      root.RequireTable("treatment").Fail("area", "is \"automatic\", but no [plugins.*.params] has an automatic_path of at least 3 x y z points");
    }
  }

  // the registration cameras must be depth plugins of this cell (their kind is known once loaded:
  // the runtime checks it; here, that the names exist)
  for (const std::string& name : cell.vision.registration_cameras) {
    const bool found = std::any_of(cell.plugins.begin(), cell.plugins.end(), [&](const PluginConfig& p) { return p.name == name; });
    if (!found) root.RequireTable("vision").Fail("registration_cameras", "names '" + name + "', which is not a [plugins.*] instance of this cell");
  }
  doc->RejectUnknownKeys();
  return cell;
}

std::filesystem::path DefaultCellConfigPath() {
  const std::filesystem::path relative = "cells/default.toml";
  if (const char* env = std::getenv("AVT_ASSETS_DIR"); env && *env) {
    return std::filesystem::path(env) / relative;
  }
  return std::filesystem::path(AVT_SOURCE_ASSETS_DIR) / relative;
}

}  // namespace avt::config
