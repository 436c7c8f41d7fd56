#include "avt/config/cell_config.h"

#include <cstdlib>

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
