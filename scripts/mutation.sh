#!/usr/bin/env bash
# Mutation run over the safety checks: each mutation of the list (test/mutation/safety_checks.txt
# describes the format) is applied to the working tree in turn, the executables of its tests are
# rebuilt with ninja and the tests run with ctest. A mutation is "killed" when a test fails, a
# "build error" when the mutated tree does not build (counted apart, not as killed), "survived"
# when every test passes: a check no test holds. The file is restored after each mutation, also
# on Ctrl-C or a failure of the script (a run killed outright is undone by the next one, from
# BUILD/mutation/applied). Prints a table and the score (killed / total); exit 0 only when every
# mutation is killed.
#
#   scripts/mutation.sh [--build DIR] [--list FILE] [--json FILE] [--only REGEX] [--jobs N]
#     --build  the build folder, configured with Ninja (default: build)
#     --list   the mutations (default: test/mutation/safety_checks.txt)
#     --json   also write the results there: the score, and per mutation its result, time and
#              the tests that failed
#     --only   run only the mutations whose name matches this (grep -E) regex
#     --jobs   parallel jobs of ninja and ctest (default: $MUTATION_JOBS, else the number of
#              cores)
#
# The unmutated tests run first: if one fails the run stops (exit 2), as every mutation would
# count as killed. At the end the touched executables are rebuilt from the restored sources, so
# the build folder is left as it would be without the run. ctest runs it as `mutation_safety_checks`
# (label `mutation`, not in scripts/test.sh's run).
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
list=$root/test/mutation/safety_checks.txt
json=""
only=""
jobs=${MUTATION_JOBS:-$(nproc)}
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --list) list=$2; shift 2 ;;
    --json) json=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h | --help) usage ;;
    *) echo "mutation: unknown argument $1" >&2; usage ;;
  esac
done
build=$(cd "$build" 2>/dev/null && pwd) || { echo "mutation: no build folder $build" >&2; exit 2; }
[ -f "$build/build.ninja" ] || { echo "mutation: $build is not a Ninja build folder" >&2; exit 2; }
[ -f "$list" ] || { echo "mutation: no list $list" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/mutation.XXXXXX")

# ---- the list ----
names=() files=() finds=() replaces=() tests=()
entry_name="" entry_file="" entry_find="" entry_replace="" entry_tests="" have_find=0 have_replace=0
line_no=0
die_list() { echo "mutation: $list:$line_no: $*" >&2; exit 2; }
flush_entry() {
  [ -z "$entry_name$entry_file$entry_tests" ] && [ $have_find = 0 ] && [ $have_replace = 0 ] && return
  [ -n "$entry_name" ] || die_list "an entry without name"
  [ -n "$entry_file" ] || die_list "$entry_name: no file"
  { [ $have_find = 1 ] && [ -n "$entry_find" ]; } || die_list "$entry_name: no find"
  [ $have_replace = 1 ] || die_list "$entry_name: no replace"
  [ -n "$entry_tests" ] || die_list "$entry_name: no tests"
  local n
  for n in "${names[@]}"; do [ "$n" != "$entry_name" ] || die_list "$entry_name: named twice"; done
  if [ -z "$only" ] || grep -Eq -- "$only" <<<"$entry_name"; then
    names+=("$entry_name") files+=("$entry_file") finds+=("$entry_find")
    replaces+=("$entry_replace") tests+=("$entry_tests")
  fi
  entry_name="" entry_file="" entry_find="" entry_replace="" entry_tests="" have_find=0
  have_replace=0
}
while IFS= read -r line || [ -n "$line" ]; do
  line_no=$((line_no + 1))
  case $line in
    "") flush_entry; continue ;;
    "#"*) continue ;;
  esac
  key=${line%%:*}
  [ "$key" != "$line" ] || die_list "not a 'key: value' line"
  value=${line#*:}
  value=${value# }
  case $key in
    name) entry_name=$value ;;
    file) entry_file=$value ;;
    find) entry_find=$value have_find=1 ;;
    find+) [ $have_find = 1 ] || die_list "find+ before find"; entry_find+=$'\n'$value ;;
    replace) entry_replace=$value have_replace=1 ;;
    replace+) [ $have_replace = 1 ] || die_list "replace+ before replace"; entry_replace+=$'\n'$value ;;
    tests) entry_tests=$value ;;
    *) die_list "unknown key '$key'" ;;
  esac
done <"$list"
flush_entry
total=${#names[@]}
[ "$total" -gt 0 ] || { echo "mutation: no mutation selected" >&2; exit 2; }

# The whole text of a file, trailing newlines included.
read_file() { IFS= read -r -d '' "$2" <"$1" || true; }
# How often the literal text $2 occurs in $1.
count_of() {
  local text=$1 pat=$2 rest
  rest=${text//"$pat"/}
  echo $(((${#text} - ${#rest}) / ${#pat}))
}

# ---- restoring ----
# While a mutation is applied, $state holds the file's path, its original text and the mutated
# text. Restoring writes the original over the mutated file (a new mtime: ninja rebuilds from
# it). If someone changed the file meanwhile (an editor, a formatter run over the tree), the
# change from the mutated text back to the original is merged into what the file holds now
# (git merge-file; where both touched the same lines, the original's win). A run killed outright
# (SIGKILL, a ctest time-out) leaves $state behind: the next run restores from it first.
state=$build/mutation/applied
current="" original="" mutated=""
restore() {
  [ -n "$current" ] || return 0
  local now
  read_file "$current" now
  if [ "$now" == "$mutated" ]; then
    printf '%s' "$original" >"$current"
  elif git merge-file --theirs -p "$current" "$state/mutated" "$state/original" \
    >"$state/merged" 2>/dev/null; then
    cat "$state/merged" >"$current"
    echo "mutation: $current changed while mutated: the mutation was undone in its new text" \
      "(check it: git diff ${current#"$root"/})" >&2
  else
    echo "mutation: $current changed while mutated and the change cannot be undone in it:" \
      "restore it by hand from $state/original, then remove $state" >&2
    current=""
    return 1
  fi
  current=""
  rm -rf "$state"
}
# Records the mutation about to be applied to $current.
remember() {
  mkdir -p "$state"
  printf '%s' "$current" >"$state/path"
  printf '%s' "$original" >"$state/original"
  printf '%s' "$mutated" >"$state/mutated"
}
if [ -d "$state" ]; then
  read_file "$state/path" current
  read_file "$state/original" original
  read_file "$state/mutated" mutated
  echo "mutation: an earlier run stopped with $current mutated: restoring it" >&2
  restore || exit 3
fi
interrupted() {
  local was=$current
  restore
  echo "mutation: interrupted${was:+; $was restored}" >&2
  exit 130
}
trap interrupted INT TERM
trap 'restore; rm -rf "$work"' EXIT

# Every snippet must occur exactly once, before anything is touched.
bad=0
for i in "${!names[@]}"; do
  f=$root/${files[$i]}
  if [ ! -f "$f" ]; then
    echo "mutation: ${names[$i]}: no file ${files[$i]}" >&2; bad=1; continue
  fi
  read_file "$f" text
  n=$(count_of "$text" "${finds[$i]}")
  if [ "$n" != 1 ]; then
    echo "mutation: ${names[$i]}: the snippet occurs $n times in ${files[$i]}, not once" >&2
    bad=1
  fi
done
[ $bad = 0 ] || exit 2

# ---- tests and their executables ----
# ctest runs the build's tests from a folder of its own, so its logs (Testing/) do not overwrite
# those of a ctest that runs this script.
tests_dir=$work/ctest
mkdir -p "$tests_dir"
printf 'subdirs("%s")\n' "$build" >"$tests_dir/CTestTestfile.cmake"
# The tests a regex selects in this build, one name a line.
tests_of() { ctest --test-dir "$tests_dir" -N -R "$1" 2>/dev/null | sed -n 's/^ *Test *#[0-9]*: \(.*\)$/\1/p'; }
# Of those, the ones ninja knows as targets (GoogleTest executables carry the test's name).
targets_of() {
  local t
  for t in $(tests_of "$1"); do
    ninja -C "$build" -t query "$t" >/dev/null 2>&1 && echo "$t"
  done
}
# Builds the targets of regex $1 and runs its tests; logs to $2. 0: passed, 1: a test failed,
# 2: the build failed, 3: no test matched.
build_and_test() {
  local regex=$1 log=$2 targets
  mapfile -t targets < <(targets_of "$regex")
  [ -n "$(tests_of "$regex")" ] || return 3
  if [ ${#targets[@]} -gt 0 ]; then
    nice ninja -C "$build" -j "$jobs" "${targets[@]}" >"$log.build" 2>&1 || return 2
  fi
  ctest --test-dir "$tests_dir" -R "$regex" -j "$jobs" --no-tests=error --output-on-failure \
    >"$log.test" 2>&1 || return 1
  return 0
}
# The tests ctest reported failing in log $1, space separated.
failed_tests() {
  sed -n '/The following tests FAILED/,$ s/^[[:space:]]*[0-9]* - \([^ ]*\).*$/\1/p' "$1" | tr '\n' ' ' |
    sed 's/ $//'
}

all_regex=""
declare -A seen_regex=()
for r in "${tests[@]}"; do
  [ -n "${seen_regex[$r]:-}" ] && continue
  seen_regex[$r]=1
  all_regex+="${all_regex:+|}($r)"
done

echo "mutation: $total mutations from ${list#"$root"/}, build $build"
start=$SECONDS
build_and_test "$all_regex" "$work/baseline"
case $? in
  0) ;;
  1) cat "$work/baseline.test" >&2; echo "mutation: the unmutated tests fail: fix them first" >&2; exit 2 ;;
  2) tail -n 30 "$work/baseline.build" >&2; echo "mutation: the unmutated tree does not build" >&2; exit 2 ;;
  3) echo "mutation: no test matches $all_regex in $build" >&2; exit 2 ;;
esac
echo "mutation: baseline passes ($((SECONDS - start)) s)"

# ---- the run ----
results=() seconds=() killers=()
killed=0 survived=0 build_errors=0 no_tests=0
for i in "${!names[@]}"; do
  t0=$SECONDS
  f=$root/${files[$i]}
  read_file "$f" original
  mutated=${original/"${finds[$i]}"/"${replaces[$i]}"}
  current=$f
  remember
  printf '%s' "$mutated" >"$f"
  build_and_test "${tests[$i]}" "$work/run"
  rc=$?
  restore || exit 3
  killer=""
  case $rc in
    0) result=survived; survived=$((survived + 1)) ;;
    1) result=killed; killed=$((killed + 1)); killer=$(failed_tests "$work/run.test") ;;
    2) result="build error"; build_errors=$((build_errors + 1))
       tail -n 20 "$work/run.build" >&2 ;;
    *) result="no test"; no_tests=$((no_tests + 1)) ;;
  esac
  results+=("$result") seconds+=($((SECONDS - t0))) killers+=("$killer")
  printf 'mutation: [%d/%d] %-50s %-11s %4d s  %s\n' $((i + 1)) "$total" "${names[$i]}" "$result" \
    $((SECONDS - t0)) "$killer"
done

# The executables were last built from mutated sources: rebuild them from the restored ones.
mapfile -t all_targets < <(targets_of "$all_regex")
if [ ${#all_targets[@]} -gt 0 ]; then
  nice ninja -C "$build" -j "$jobs" "${all_targets[@]}" >"$work/final.build" 2>&1 ||
    { tail -n 30 "$work/final.build" >&2; echo "mutation: the restored tree does not build" >&2; }
fi
elapsed=$((SECONDS - start))

# ---- report ----
echo
printf '%-50s %-11s %6s  %s\n' mutation result time "failing tests"
for i in "${!names[@]}"; do
  printf '%-50s %-11s %5ss  %s\n' "${names[$i]}" "${results[$i]}" "${seconds[$i]}" "${killers[$i]}"
done
score=$(awk -v k=$killed -v n="$total" 'BEGIN { printf "%.1f", 100 * k / n }')
echo
echo "mutation score: $killed / $total killed ($score %); $survived survived, $build_errors build" \
  "errors, $no_tests without tests; $elapsed s"
for i in "${!names[@]}"; do
  [ "${results[$i]}" = survived ] && echo "survived: ${names[$i]} (${files[$i]}): no test holds it"
done

if [ -n "$json" ]; then
  esc() {
    local s=$1
    s=${s//\\/\\\\}
    s=${s//\"/\\\"}
    s=${s//$'\n'/\\n}
    s=${s//$'\t'/\\t}
    printf '"%s"' "$s"
  }
  mkdir -p "$(dirname "$json")"
  {
    printf '{"list": %s, "build": %s, "total": %d, "killed": %d, "survived": %d, ' \
      "$(esc "${list#"$root"/}")" "$(esc "$build")" "$total" "$killed" "$survived"
    printf '"build_errors": %d, "no_tests": %d, "score": %s, "seconds": %d, "mutations": [' \
      "$build_errors" "$no_tests" "$(awk -v k=$killed -v n="$total" 'BEGIN { printf "%.4f", k / n }')" \
      "$elapsed"
    for i in "${!names[@]}"; do
      [ "$i" = 0 ] || printf ', '
      printf '\n  {"name": %s, "file": %s, "find": %s, "replace": %s, "tests": %s, ' \
        "$(esc "${names[$i]}")" "$(esc "${files[$i]}")" "$(esc "${finds[$i]}")" \
        "$(esc "${replaces[$i]}")" "$(esc "${tests[$i]}")"
      printf '"result": %s, "seconds": %d, "failed_tests": [' "$(esc "${results[$i]}")" "${seconds[$i]}"
      sep=""
      for t in ${killers[$i]}; do printf '%s%s' "$sep" "$(esc "$t")"; sep=", "; done
      printf ']}'
    done
    printf '\n]}\n'
  } >"$json"
  echo "mutation: results in $json"
fi
[ "$killed" = "$total" ]
