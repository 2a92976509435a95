#!/usr/bin/env bash
# Every tracked C++ file stays under 800 lines and every function under 150 (universal-ctags
# finds where each function ends), so that no file or function grows into several jobs.
set -euo pipefail
cd "$1"
files=$(git ls-files '*.cpp' '*.hpp' '*.h')
status=0
long_files=$(echo "$files" | xargs wc -l | awk '$2 != "total" && $1 > 800 {print "  " $2 ": " $1 " lines"}')
if [ -n "$long_files" ]; then echo "files over 800 lines:"; echo "$long_files"; status=1; fi
long_functions=$(echo "$files" | ctags -L - --languages=C++ --kinds-C++=f --fields=+ne -x \
  --_xformat="%{line} %{end} %N %F" | awk '{n = $2 - $1 + 1; if (n > 150) print "  " $4 ":" $1 ": " $3 ", " n " lines"}')
if [ -n "$long_functions" ]; then echo "functions over 150 lines:"; echo "$long_functions"; status=1; fi
n=$(echo "$files" | wc -l)
[ "$status" -eq 0 ] && echo "$n files: none over 800 lines, no function over 150"
exit "$status"
