#!/usr/bin/env bash
# Installs the build into a scratch prefix, builds the program it ships in examples/sim
# against it with find_package(galileo) only (it checks that galileo::core, plugin_sdk, legged,
# mpc and sim are there), and runs the installed Go1 stand scenario through galileo::sim: the
# robot must stand for the whole second with every MPC update solved.
# With --build-tree as a third argument, the same from the build tree, not installed
# (-DCMAKE_PREFIX_PATH=<build>).
set -euo pipefail
build="$1"
work="$2"
mode="${3:-install}"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
if [ "$mode" = "--build-tree" ]; then
  prefix="$build"
else
  cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
  prefix="$work/prefix"
fi
share="$prefix/share/galileo"
cmake -S "$share/examples/sim" -B "$work/sim" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log" 2>&1 || fail "configure: $(cat "$work/configure.log")"
cmake --build "$work/sim" > "$work/build.log" 2>&1 || fail "build: $(cat "$work/build.log")"
# Only the plugins beside the library found: none from the environment.
out=$(env -u GALILEO_PLUGIN_PATH "$work/sim/stand" "$share/examples/scenarios/go1_stand.yaml" 1.0 2>&1) ||
  fail "stand: $out"
case "$out" in
  "stood after 1.00 s"*) ;;
  *) fail "unexpected report: $out" ;;
esac
rm -rf "$work"
echo "out-of-tree program on galileo::sim ($mode): $out"
