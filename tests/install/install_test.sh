#!/usr/bin/env bash
# Installs the build into a scratch prefix, builds the plugin example it ships
# (examples/plugins) against it with find_package(galileo) only, and solves the example's
# problems with the installed galileo: the swing-up on the circle must cost what it costs
# with the angle on R, and the full turn on the circle the analytic 6 pi^2. With a third
# argument (a Python interpreter), the installed Python package solves the turn as well.
set -euo pipefail
build="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
project="$work/prefix/share/galileo/examples/plugins"
cmake -S "$project" -B "$work/plugin" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/plugin" > "$work/build.log"
export GALILEO_PLUGIN_PATH="$work/plugin"
galileo="$work/prefix/bin/galileo"

# To stderr: solve's output is captured.
fail() { echo "FAIL: $*" >&2; exit 1; }

"$galileo" plugins --json > "$work/plugins.json"
for name in pendulum circle_pendulum circle ipopt; do
  grep -q "\"name\": \"$name\"" "$work/plugins.json" || fail "plugin '$name' not found"
done

# The example's own GoogleTest suite on the installed galileo::testing, and check-plugin.
[ -x "$work/plugin/plugins_test" ] || fail "plugins_test was not built (GoogleTest, galileo::testing)"
"$work/plugin/plugins_test" > "$work/plugins_test.log" 2>&1 ||
  fail "the example's own tests failed: $(cat "$work/plugins_test.log")"
"$galileo" check-plugin "$work/plugin/pendulum.so" --params '{length: 0.5}' > "$work/check.log" 2>&1 ||
  fail "check-plugin pendulum.so: $(cat "$work/check.log")"
grep -q "2 plugin(s), 0 failed" "$work/check.log" || fail "check-plugin pendulum.so: $(cat "$work/check.log")"
"$galileo" check-plugin circle --radius 3 > "$work/check.log" 2>&1 ||
  fail "check-plugin circle: $(cat "$work/check.log")"

# Solves examples/plugins/NAME.yaml; prints its objective after checking that it converged.
solve() {
  "$galileo" solve "$project/$1.yaml" --out "$work/$1" --quiet > "$work/$1.log" 2>&1 ||
    fail "$1: galileo solve failed: $(cat "$work/$1.log")"
  grep -q '"status": "success"' "$work/$1/summary.json" || fail "$1 did not converge"
  sed -n 's/^  "objective": \([^,]*\),$/\1/p' "$work/$1/summary.json"
}
# |a - b| <= tol (1 + |b|)
close() {
  awk -v a="$1" -v b="$2" -v tol="$3" \
    'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b; exit !(a != "" && d <= tol * (1 + m)) }'
}

swing=$(solve swing)
swing_circle=$(solve swing_circle)
grep -q '"manifold": "circle x euclidean(1)"' "$work/swing_circle/summary.json" ||
  fail "swing_circle did not run on the circle plugin"
close "$swing_circle" "$swing" 1e-9 || fail "swing-up costs $swing_circle on the circle, $swing on R"

turn=$(solve turn_circle)
six_pi2=$(awk 'BEGIN { printf "%.15g", 6 * atan2(0, -1)^2 }')
close "$turn" "$six_pi2" 1e-9 || fail "full turn costs $turn, analytic 6 pi^2 = $six_pi2"

# The installed Python package, when this build has one (the interpreter is the third
# argument): from the prefix alone it finds its library and the plugins, and solves as the
# installed command line does.
python="${3:-}"
if [ -n "$python" ]; then
  init=$(find "$work/prefix" -path '*/galileo/__init__.py' | head -n 1)
  [ -n "$init" ] || fail "the Python package was not installed under $work/prefix"
  site=$(dirname "$(dirname "$init")")
  py_turn=$(PYTHONPATH="$site" "$python" -c \
    'import galileo, sys; r = galileo.solve(sys.argv[1]); assert r.converged, r.status; print(repr(r.objective))' \
    "$project/turn_circle.yaml" 2> "$work/python.log") ||
    fail "the installed Python package: $(cat "$work/python.log")"
  close "$py_turn" "$turn" 1e-12 || fail "Python's full turn costs $py_turn, the command line's $turn"
fi

rm -rf "$work"
echo "install + out-of-tree plugins: ok (swing-up $swing on R, $swing_circle on the circle;" \
  "full turn $turn, 6 pi^2 = $six_pi2)"
