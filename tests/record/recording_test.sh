#!/usr/bin/env bash
# The recording, checked by software nobody here wrote, and its failure modes:
#   1. experiment 1 recorded: @mcap/core reads it (indexes, summary, CRCs), Foxglove's ROS 2
#      parser decodes every message, the periods equal the CSV log's rows (zstd chunks, and LZ4
#      chunks read by lz4js); the scene and the raw wrench are checked too; a vision scenario's
#      recording holds its clouds (PointCloud2, decoded and checked point by point);
#   2. a --realtime run killed with SIGKILL mid-run: `avteleop recover` makes the file whole, and
#      it holds every period older than 1 s before the kill (the CSV's last row stands for it);
#   3. the recording on a full filesystem (a 256 KiB tmpfs this test mounts; /dev/full without
#      root): the run completes with the same robot figures as 1, says the recording stopped, and
#      exits 1.
# usage: recording_test.sh AVTELEOP SOURCE_DIR BUILD_DIR. Exit 77 (skipped) without node or npm's
# registry, saying which.
set -uo pipefail
avteleop=$(realpath "$1") src=$(realpath "$2") build=$(realpath "$3")
work=$build/test-scratch/recording
js=$build/npm-mcap
rm -rf "$work" && mkdir -p "$work" "$js"
scenario=$src/assets/scenarios/experiment1_three_points.toml

if ! command -v node >/dev/null; then
  echo "SKIPPED: node is not installed (the reference MCAP reader is TypeScript: @mcap/core)"
  exit 77
fi
packages=(@mcap/core@2 fzstd@0.1 lz4js@0.2 @foxglove/rosmsg@5 @foxglove/rosmsg2-serialization@2 @foxglove/crc@0.0.3)
if [[ ! -d $js/node_modules/@mcap/core || ! -d $js/node_modules/@foxglove/rosmsg2-serialization || ! -d $js/node_modules/lz4js ]]; then
  if ! timeout 180 npm install --prefix "$js" --no-audit --no-fund --loglevel=error "${packages[@]}" >"$work/npm.log" 2>&1; then
    echo "SKIPPED: npm cannot install ${packages[*]} (no registry?):"
    tail -5 "$work/npm.log"
    exit 77
  fi
fi
cp "$src/tests/record/check_recording.mjs" "$js/"
echo "reference reader: @mcap/core $(node -p "require('$js/node_modules/@mcap/core/package.json').version")"
failed=0
fail() { echo "FAIL: $*"; failed=1; }

# 1. a whole run
"$avteleop" run --headless --scenario "$scenario" --duration 20 --record "$work/run.mcap" --log "$work/run.csv" \
  --out "$work" >"$work/run.out" 2>&1 || fail "the recorded run exited $?"
grep "recording" "$work/run.out"
node "$js/check_recording.mjs" "$work/run.mcap" "$work/run.csv" || fail "the reference reader on a whole run"
"$avteleop" report "$work/run.mcap" --out "$work/report" >"$work/report.out" 2>&1 || fail "report of the recording"
"$avteleop" report "$work/run.csv" --out "$work/report_csv" >/dev/null 2>&1 || fail "report of the CSV"
cmp -s "$work/report/summary.json" "$work/report_csv/summary.json" || fail "the recording's report differs from the CSV's"

# 1a. LZ4 chunks, read with the JS LZ4 decoder lz4js
"$avteleop" run --headless --scenario "$scenario" --duration 10 --record "$work/lz4.mcap" --record-compression lz4 \
  --log "$work/lz4.csv" --out "$work" >"$work/lz4.out" 2>&1 || fail "the lz4-recorded run exited $?"
grep "recording" "$work/lz4.out"
node "$js/check_recording.mjs" "$work/lz4.mcap" "$work/lz4.csv" --lz4 || fail "the reference reader on LZ4 chunks"

# 1b. a cell with cameras: vision's clouds too
"$avteleop" run --headless --scenario "$src/assets/scenarios/vision_no_intrusion.toml" --duration 4 \
  --record "$work/vision.mcap" --log "$work/vision.csv" --out "$work" >"$work/vision.out" 2>&1 || fail "the vision run exited $?"
grep "recording" "$work/vision.out"
node "$js/check_recording.mjs" "$work/vision.mcap" "$work/vision.csv" --cloud || fail "the reference reader on a vision run"

# 2. killed with SIGKILL mid-run
"$avteleop" run --headless --realtime --scenario "$scenario" --duration 30 --record "$work/killed.mcap" \
  --log "$work/killed.csv" --out "$work" >"$work/killed.out" 2>&1 &
pid=$!
sleep 6
kill -9 "$pid"
wait "$pid" 2>/dev/null
echo "killed after 6 s: $(wc -l <"$work/killed.csv") CSV lines, $(stat -c %s "$work/killed.mcap") bytes recorded"
"$avteleop" recover "$work/killed.mcap" --out "$work/recovered.mcap" || fail "recover"
node "$js/check_recording.mjs" "$work/recovered.mcap" "$work/killed.csv" --cut || fail "the reference reader on the recovered file"
cp "$work/killed.mcap" "$work/inplace.mcap"
"$avteleop" recover "$work/inplace.mcap" >/dev/null || fail "recover in place"
[[ -f $work/inplace.mcap.truncated ]] || fail "recover in place keeps the original"
cmp -s "$work/inplace.mcap.truncated" "$work/killed.mcap" || fail "the kept original is the original"

# 3. a full filesystem
target=/dev/full
mounted=""
if mkdir -p "$work/tiny" && mount -t tmpfs -o size=256k tmpfs "$work/tiny" 2>/dev/null; then
  target=$work/tiny/run.mcap
  mounted=$work/tiny
fi
"$avteleop" run --headless --scenario "$scenario" --duration 20 --record "$target" --log "$work/full.csv" \
  --out "$work" >"$work/full.out" 2>&1
status=$?
[[ -n $mounted ]] && umount "$mounted"
echo "recording on $([[ -n $mounted ]] && echo "a 256 KiB tmpfs" || echo /dev/full): exit $status"
grep "recording" "$work/full.out"
[[ $status == 1 ]] || fail "a run whose recording failed exits 1 (got $status)"
grep -q "the recording stopped" "$work/full.out" || fail "the recording's failure is said"
for figure in "closest approach [0-9.]* mm" "largest pressing force [0-9.]* N" "control periods"; do
  a=$(grep -o "$figure" "$work/run.out") b=$(grep -o "$figure" "$work/full.out")
  [[ -n $a && $a == "$b" ]] || fail "'$figure': '$a' recorded, '$b' on a full disk"
done
cmp -s <(cut -d, -f1-13 "$work/run.csv") <(cut -d, -f1-13 "$work/full.csv") || fail "the robot's log differs on a full disk"

[[ $failed == 0 ]] && echo "recording: all checks passed"
exit $failed
