#!/usr/bin/env bash
# Every plugin in the folder is linked -Bsymbolic (cmake/GalileoPlugin.cmake): its calls into
# code it carries bind to its own copies. Without it, the ocp_sqp plugin's Eigen kernels
# (built for this CPU) bound to the galileo executable's libraries' copies and changed its
# iterates (5 iterations on go1_trot_in_place became 4).
set -euo pipefail
dir="$1"
n=0
for p in "$dir"/*.so; do
  readelf -d "$p" | grep -q 'SYMBOLIC' || { echo "FAIL: $p is not linked -Bsymbolic" >&2; exit 1; }
  n=$((n + 1))
done
[ "$n" -gt 0 ] || { echo "FAIL: no plugins in $dir" >&2; exit 1; }
echo "$n plugins bind their own symbols"
