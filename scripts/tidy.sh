#!/usr/bin/env bash
# clang-tidy with the repository's .clang-tidy (bugprone, performance, a modernize subset).
#   scripts/tidy.sh [BUILD]        the C++ sources a change touches: those changed since
#                                  $TIDY_BASE (a commit; default: the last commit's parent),
#                                  uncommitted ones included. What CI runs (ctest tidy_changed).
#   scripts/tidy.sh --all [BUILD]  every source of the build (many minutes on 2 cores;
#                                  ctest -L tidy runs it).
# TIDY_JOBS: parallel clang-tidy processes (default: the number of cores).
# BUILD is a configured build folder (compile_commands.json, generated headers); default build.
# A header is checked through the sources that include it. Exit 1 on any finding.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
all=0
if [[ ${1:-} == --all ]]; then
  all=1
  shift
fi
build=${1:-$root/build}
db=$build/compile_commands.json
[[ -f $db ]] || { echo "tidy: no $db (configure the build first)" >&2; exit 2; }
tidy=$(command -v clang-tidy-14 || command -v clang-tidy || true)
[[ -n $tidy ]] || { echo "tidy: clang-tidy not installed (scripts/setup.sh installs it)" >&2; exit 2; }

# The sources the build compiles, relative to the repository (generated code left out).
mapfile -t compiled < <(python3 - "$db" "$root" <<'PY'
import json, os, sys
db, root = sys.argv[1], sys.argv[2]
seen = set()
for e in json.load(open(db)):
    f = os.path.normpath(os.path.join(e["directory"], e["file"]))
    rel = os.path.relpath(f, root)
    if not rel.startswith("..") and not rel.startswith("build") and rel not in seen:
        seen.add(rel)
        print(rel)
PY
)

cd "$root"
if ((all)); then
  files=("${compiled[@]}")
else
  # The change: since $TIDY_BASE, else the last commit (against its first parent, so a merge
  # counts what it brings in), plus what is not committed yet.
  base=${TIDY_BASE:-}
  if [[ -z $base ]] && git rev-parse -q --verify HEAD^ >/dev/null; then base=HEAD^; fi
  if [[ -n $base ]]; then
    changed=$(git diff --name-only "$base" --)
  else
    changed=$(git diff-tree -r --no-commit-id --name-only --root HEAD; git diff --name-only HEAD --)
  fi
  files=()
  for f in "${compiled[@]}"; do
    if grep -qxF "$f" <<<"$changed"; then files+=("$f"); fi
  done
fi
echo "tidy: ${#files[@]} file(s) with $($tidy --version | grep -o 'version [0-9.]*')"
((${#files[@]})) || exit 0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
printf '%s\0' "${files[@]}" |
  xargs -0 -n 4 -P "${TIDY_JOBS:-$(nproc)}" "$tidy" -p "$build" --quiet >"$log" 2>/dev/null || status=$?
if ((status)) || grep -q 'warning:\|error:' "$log"; then
  grep -A3 'warning:\|error:' "$log" | head -200
  echo "tidy: findings above (fix them, or say in .clang-tidy why a check does not apply)" >&2
  exit 1
fi
echo "tidy: clean"
