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
