#!/usr/bin/env bash
# Fails (exit 1) naming every tracked C++ file that does not match .clang-format, with the first
# lines clang-format would change; exit 0 when all match. `--fix` formats them in place instead.
# Run from anywhere inside the checkout; ctest runs it as `format_check` (label `style`).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
command -v clang-format >/dev/null || { echo "check_format: clang-format is not installed" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=0
for f in "${files[@]}"; do
  if ! out=$(clang-format --dry-run -Werror "$f" 2>&1); then
    echo "$out" | head -n 3
    bad=$((bad + 1))
  fi
done
if [ "$bad" -gt 0 ]; then
  echo "check_format: $bad of ${#files[@]} files do not match .clang-format (fix: bash scripts/check_format.sh --fix)"
  exit 1
fi
echo "check_format: all ${#files[@]} files match .clang-format"
