#!/usr/bin/env bash
# An integrator's first plugin, built exactly as docs/PLUGINS.md says, against the installed SDK
# only (nothing of the source tree is on its include path): install avteleop to a prefix, copy
# the template, rename it, build it out of tree, list it, run the conformance check on it.
set -euo pipefail
build_dir=$1   # the avteleop build tree
work=$2        # a scratch folder
rm -rf "$work"
mkdir -p "$work"

cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
avteleop="$work/prefix/bin/avteleop"
# the installed program searches its own prefix, not the build tree it was made in
AVT_PLUGIN_PATH= "$avteleop" plugins >"$work/installed.txt"
grep -qF "$work/prefix/lib/avteleop/plugins" "$work/installed.txt"
if grep -qF "$(cd "$build_dir" && pwd)/lib/avteleop/plugins" "$work/installed.txt"; then
  echo "the installed avteleop searches the build tree:"; cat "$work/installed.txt"; exit 1
fi

cp -r "$work/prefix/share/avteleop/plugin-template" "$work/my_robot"
sed -i 's/org\.avteleop\.template\.robot/com.example.my_robot/; s/"Template robot (first-order joint lag)"/"My robot"/' \
  "$work/my_robot/template_robot.cpp"
cmake -S "$work/my_robot" -B "$work/my_robot/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/my_robot/build"

# the built file exports the entry and nothing else
exported=$(nm -D --defined-only "$work/my_robot/build/template_robot.so" | awk '{print $3}')
[[ "$exported" == "avt_plugin_entry" ]] || { echo "exports: $exported"; exit 1; }

AVT_PLUGIN_PATH="$work/my_robot/build" "$avteleop" plugins | tee "$work/list.txt"
grep -q "com.example.my_robot" "$work/list.txt"
"$avteleop" plugins check "$work/my_robot/build/template_robot.so"

# --- A plugin set in C (robot, F/T sensor, controller), from the installed SDK's CMake package
# and avt/abi.h alone, that names no robot: each takes the cell's (avt.robot-model/1). Then the
# failure cases, each with the message docs/PLUGINS.md promises.
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cmake -S "$src/tests/sdk/c_plugins" -B "$work/c_plugins" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/c_plugins"
c_set="$work/c_plugins/c_plugin_set.so"
export AVT_PLUGIN_PATH="$work/c_plugins"
expect() {  # expect STATUS PATTERN -- command...: the command exits STATUS and prints PATTERN
  local status=$1 pattern=$2; shift 3
  set +e; "$@" >"$work/out.txt" 2>&1; local got=$?; set -e
  if [[ $got != "$status" ]] || ! grep -qF -- "$pattern" "$work/out.txt"; then
    echo "FAILED: $* (exit $got, expected $status, '$pattern')"; cat "$work/out.txt"; exit 1
  fi
  echo "ok: $* -> exit $got, '$pattern'"
}

# the conformance check, with the robot the check's host offers
cat >"$work/check.toml" <<TOML
[check]
urdf = "$src/assets/robots/kr6r900sixx/kr6r900sixx.urdf"
base_link = "base_link"
tip_link = "polisher_tcp"
robot_q = [0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 0.0]
TOML
expect 0 "verdict: PASS" -- "$avteleop" plugins check "$c_set" --params "$work/check.toml"
grep -q "ok: com.example.c.robot: write_command refuses a NaN command" "$work/out.txt"
grep -q "ok: com.example.c.controller: step gives a finite command of 6 joints" "$work/out.txt"
grep -q "ok: com.example.c.wrench: samples advance" "$work/out.txt"
# a driver that takes anything fails the check, saying what it took
{ echo "accept_anything = true"; cat "$work/check.toml"; } >"$work/check_broken.toml"
expect 1 "FAIL: com.example.c.robot: write_command accepted a command with NaN" -- \
  "$avteleop" plugins check "$c_set" --params "$work/check_broken.toml"
# without a robot model the plugins say what they need
expect 1 "needs the cell's robot: a host with avt.robot-model/1" -- "$avteleop" plugins check "$c_set"

# a cell of them, the robot named once
cell() {  # cell FILE [EXTRA LINES for the params tables, as "table|line"]
  local file=$1; shift
  {
    echo "[robot]"
    echo "urdf = \"$src/assets/robots/kr6r900sixx/kr6r900sixx.urdf\""
    echo 'base_link = "base_link"'
    echo 'tip_link = "polisher_tcp"'
    echo 'home = [0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 0.0]'
    echo "[workpiece]"
    echo "mesh = \"$src/assets/workpieces/door_panel.obj\""
    echo 'xyz = [0.50, 0.0, 0.27]'
    echo "[plugins.arm]"
    echo 'plugin = "com.example.c.robot"'
    echo 'period = 0.002'
    echo "[plugins.ft]"
    echo 'plugin = "com.example.c.wrench"'
    echo 'period = 0.01'
    echo "[plugins.ft.params]"
    echo 'bias = [0.5, 0.0, -1.0]'
    for extra in "$@"; do if [[ ${extra%%|*} == ft ]]; then echo "${extra#*|}"; fi; done
    echo "[plugins.controller]"
    echo 'plugin = "com.example.c.controller"'
    echo 'period = 0.01'
    echo "[plugins.controller.params]"
    echo 'speed = 0.5'
    for extra in "$@"; do if [[ ${extra%%|*} == controller ]]; then echo "${extra#*|}"; fi; done
  } >"$file"
}
cell "$work/cell.toml"
expect 0 "ran 2.00 s simulated" -- "$avteleop" run --headless --cell "$work/cell.toml" --duration 2 --out "$work/run"
# a parameter of the wrong type: the file, line, key, type and value
cell "$work/cell_type.toml" 'ft|gain = "high"'
expect 1 "cell_type.toml:17: plugins.ft.params.gain: expected a finite number, found a string (\"high\")" -- \
  "$avteleop" run --headless --cell "$work/cell_type.toml" --duration 2 --out "$work/run_type"
# a controller written for another tool frame: refused with both chains
cell "$work/cell_tip.toml" 'controller|tip_link = "tool0"'
expect 1 "plugins.controller.params.tip_link: names the chain base_link -> tool0, 6 joints" -- \
  "$avteleop" run --headless --cell "$work/cell_tip.toml" --duration 2 --out "$work/run_tip"
grep -qF "but the cell's robot ([robot] in cell_tip.toml) is base_link -> polisher_tcp, 6 joints" "$work/out.txt"
# a controller whose job ends (AVT_ENDED): said as a normal end, the robot holds, exit 0
cell "$work/cell_end.toml" 'controller|end_after = 50'
expect 0 "ended (its stream's normal end): controller: step reported the end of its stream (AVT_ENDED) at t = 0.500 s" -- \
  "$avteleop" run --headless --cell "$work/cell_end.toml" --duration 2 --out "$work/run_end"
echo "the C plugin set: built out of tree, checked, run, and its failure cases as documented"
