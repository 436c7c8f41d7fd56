#include "avt/config/scenario_config.h"

#include <cmath>

#include "avt/config/document.h"

namespace avt::config {

ScenarioConfig LoadScenarioConfig(const std::filesystem::path& file) {
  auto doc = Document::ParseFile(file);
  const Table root = doc->root();
  ScenarioConfig scenario;
  scenario.source = file;
  scenario.name = root.GetString("name", file.stem().string());
  scenario.cell = root.RequireExistingPath("cell");
  scenario.duration = root.RequireDouble("duration");
  if (!(scenario.duration > 0.0 && scenario.duration <= 3600.0)) root.Fail("duration", "must be in (0, 3600] s");

  if (auto op = root.OptionalTable("operator")) {
    scenario.has_operator = true;
    OperatorScript& script = scenario.operator_script;
    script.speed = op->GetDouble("speed", script.speed);
    if (!(script.speed > 0.0 && script.speed <= 1.0)) op->Fail("speed", "must be in (0, 1] m/s");
    script.approach_axis = op->GetVec3("approach_axis", script.approach_axis);
    if (std::hypot(script.approach_axis[0], script.approach_axis[1], script.approach_axis[2]) < 1e-9) {
      op->Fail("approach_axis", "must not be zero");
    }
    for (const Table& step_table : op->ArrayOfTables("step")) {
      OperatorStep step;
      const std::string action = step_table.RequireString("action");
      step.line = step_table.LineOf("action");
      if (action == "engage") {
        step.action = OperatorStep::Action::kEngage;
      } else if (action == "release") {
        step.action = OperatorStep::Action::kRelease;
      } else if (action == "move") {
        step.action = OperatorStep::Action::kMove;
        step.to = step_table.RequireVec3("to");
        step.speed = step_table.GetDouble("speed", 0.0);
      } else if (action == "press") {
        step.action = OperatorStep::Action::kPress;
        step.depth = step_table.RequireDouble("depth");
        step.speed = step_table.GetDouble("speed", 0.0);
      } else if (action == "path") {
        step.action = OperatorStep::Action::kPath;
        const std::vector<double> flat = step_table.RequireNumbers("points");
        if (flat.empty() || flat.size() % 3 != 0) step_table.Fail("points", "needs x, y, z triples (m)");
        for (size_t i = 0; i < flat.size(); i += 3) step.points.push_back({flat[i], flat[i + 1], flat[i + 2]});
        step.speed = step_table.GetDouble("speed", 0.0);
      } else if (action == "return") {
        step.action = OperatorStep::Action::kReturn;
        step.time = step_table.GetDouble("time", 1.5);
        if (!(step.time > 0.0)) step_table.Fail("time", "must be > 0 s");
      } else if (action == "slow") {
        step.action = OperatorStep::Action::kSlow;
        step.factor = step_table.RequireDouble("factor");
        if (!(step.factor > 0.0 && step.factor <= 1.0)) step_table.Fail("factor", "must be in (0, 1]");
      } else if (action == "wait") {
        step.action = OperatorStep::Action::kWait;
        step.time = step_table.RequireDouble("time");
        if (!(step.time >= 0.0)) step_table.Fail("time", "must be >= 0 s");
      } else {
        step_table.Fail("action", "unknown action '" + action + "' (engage, release, move, press, path, wait, return, slow)");
      }
      if (step.speed < 0.0 || step.speed > 1.0) step_table.Fail("speed", "must be in [0, 1] m/s");
      step.at = step_table.GetDouble("at", -1.0);
      if (step_table.Has("at") && !(step.at >= 0.0)) step_table.Fail("at", "must be >= 0 s");
      script.steps.push_back(step);
    }
  }
  if (auto workpiece = root.OptionalTable("workpiece")) {
    // misplaced from the start only when it says so; a table with moves alone is a well-placed door
    scenario.misplaced = workpiece->Has("offset_xyz") || workpiece->Has("offset_rpy") || workpiece->Has("registered");
    scenario.misplacement.offset_xyz = workpiece->GetVec3("offset_xyz", {0, 0, 0});
    scenario.misplacement.offset_rpy = workpiece->GetVec3("offset_rpy", {0, 0, 0});
    scenario.misplacement.registered = workpiece->GetBool("registered", false);
    double last = -1.0;
    for (const Table& move : workpiece->ArrayOfTables("move")) {
      WorkpieceMove m;
      m.line = move.LineOf("at");
      m.at = move.RequireDouble("at");
      if (!(m.at > last)) move.Fail("at", "must be > 0 s and after the previous move");
      last = m.at;
      m.offset_xyz = move.GetVec3("offset_xyz", {0, 0, 0});
      m.offset_rpy = move.GetVec3("offset_rpy", {0, 0, 0});
      scenario.workpiece_moves.push_back(m);
    }
  }
  for (const Table& object_table : root.ArrayOfTables("object")) {
    SceneObject o;
    o.line = object_table.LineOf("shape");
    o.name = object_table.GetString("name", "object " + std::to_string(scenario.objects.size() + 1));
    const std::string shape = object_table.RequireString("shape");
    if (shape == "box") {
      o.shape = SceneObject::Shape::kBox;
      o.size = object_table.RequireVec3("size");
      if (!(o.size[0] > 0 && o.size[1] > 0 && o.size[2] > 0)) object_table.Fail("size", "a box's extents must be > 0 m");
    } else if (shape == "cylinder") {
      o.shape = SceneObject::Shape::kCylinder;
      const std::vector<double> size = object_table.RequireNumbers("size");
      if (size.size() != 2 || !(size[0] > 0 && size[1] > 0)) object_table.Fail("size", "a cylinder's size is [radius, length] > 0 m");
      o.size = {size[0], size[1], 0.0};
    } else {
      object_table.Fail("shape", "unknown shape '" + shape + "' (box, cylinder)");
    }
    o.xyz = object_table.RequireVec3("xyz");
    o.rpy = object_table.GetVec3("rpy", {0, 0, 0});
    o.to = object_table.GetVec3("to", o.xyz);
    o.start = object_table.GetDouble("start", 0.0);
    o.end = object_table.GetDouble("end", o.start);
    if (!(o.start >= 0.0 && o.end >= o.start)) object_table.Fail("end", "needs 0 <= start <= end (s)");
    o.appear = object_table.GetDouble("appear", 0.0);
    o.vanish = object_table.GetDouble("vanish", 1e9);
    if (!(o.appear >= 0.0 && o.vanish > o.appear)) object_table.Fail("vanish", "needs 0 <= appear < vanish (s)");
    scenario.objects.push_back(o);
  }
  for (const Table& fault_table : root.ArrayOfTables("fault")) {
    Fault fault;
    const std::string kind = fault_table.RequireString("kind");
    fault.line = fault_table.LineOf("kind");
    if (kind == "vision_dropout") {
      fault.kind = Fault::Kind::kVisionDropout;
    } else if (kind == "vision_nan") {
      fault.kind = Fault::Kind::kVisionNaN;
    } else if (kind == "operator_link_lost") {
      fault.kind = Fault::Kind::kOperatorLinkLost;
    } else if (kind == "wrench_nan") {
      fault.kind = Fault::Kind::kWrenchNaN;
    } else if (kind == "force_spike") {
      fault.kind = Fault::Kind::kForceSpike;
      fault.force = fault_table.RequireVec3("force");
    } else if (kind == "deadman_released") {
      fault.kind = Fault::Kind::kDeadmanReleased;
    } else if (kind == "haptic_dropout") {
      fault.kind = Fault::Kind::kHapticDropout;
    } else {
      fault_table.Fail("kind", "unknown fault '" + kind +
                                   "' (vision_dropout, vision_nan, operator_link_lost, wrench_nan, force_spike, "
                                   "deadman_released, haptic_dropout)");
    }
    fault.start = fault_table.RequireDouble("start");
    fault.duration = fault_table.RequireDouble("duration");
    if (!(fault.start >= 0.0) || !(fault.duration > 0.0)) fault_table.Fail("duration", "start >= 0 and duration > 0 s");
    scenario.faults.push_back(fault);
  }
  doc->RejectUnknownKeys();
  return scenario;
}

}  // namespace avt::config
