#!/usr/bin/env bash
# Every tracked C++ file is as clang-format (.clang-format at the root) writes it. To fix:
# git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$1"
git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format --dry-run --Werror
echo "$(git ls-files '*.cpp' '*.hpp' '*.h' | wc -l) files formatted"
