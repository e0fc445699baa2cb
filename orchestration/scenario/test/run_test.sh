#!/usr/bin/env bash
# `ascento scenario run` end to end on the real stack (composed, lockstep, 2 s of sim time):
#  1. a passing run: exit 0, PASS report, JUnit XML without failures, PNG plots, recording removed;
#  2. the same run with a criterion it cannot meet: exit 1, the report names the failed criterion
#     with its measured value, the seed and a reproduce command; recording, logs, plots kept;
#     the reproduce command repeats the run (same seed, same failure);
#  3. a malformed file: exit 2 with file:line: key: reason, nothing launched.
set -uo pipefail
build=$1
bin=$build/bin
work=$(mktemp -d "${TMPDIR:-/tmp}/scenario-run-test.XXXXXX")
fail() { echo "FAIL: $* (files in $work)"; exit 1; }

# The stack the runner is tested with: estimator, LQR and supervisor composed (the maneuver
# controllers are tested by their own scenarios).
cat > "$work/deployment.yaml" <<'EOF'
deployment:
  name: runner-test
  qos_variant: reliable
  processes:
    - name: stack
      executable: ascento_container
      nodes: [estimator, lqr, supervisor]
      config: [config/robot.yaml, config/controllers.yaml]
    - name: simulator
      executable: ascento_sim
      after: [stack]
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
EOF
cat > "$work/pass.yaml" <<EOF
scenario:
  name: runner-pass
  description: balance for 2 s, the runner's own end-to-end check
  deployment: $work/deployment.yaml
  world: flat
  initial_state: standing
  seed: 5
  duration_s: 2
  operator:
    timeline:
      - {t: 0.0, enable: true}
  plots: [stick_hit]
  criteria:
    - {name: upright, why: balancing at standstill, signal: theta_deg, reduce: max_abs, from_s: 0.5, below: 5}
    - {name: balancing, mode: balancing, when: final}
EOF
# The same run; one more criterion that a robot at rest cannot meet.
sed -e 's/runner-pass/runner-fail/' "$work/pass.yaml" > "$work/fail.yaml"
echo '    - {name: drives 5 m, why: impossible at rest, signal: x, reduce: final, above: 5}' >> "$work/fail.yaml"

# 1. Passing.
"$bin/ascento" scenario run "$work/pass.yaml" --out "$work/out" --junit "$work/all.xml" > "$work/pass.txt" 2> "$work/pass.err"
rc=$?
cat "$work/pass.txt"
[ $rc -eq 0 ] || { cat "$work/pass.err"; tail -n 30 "$work/out/runner-pass/log/"*.log; fail "passing scenario exited $rc"; }
grep -q '^scenario runner-pass: PASS' "$work/pass.txt" || fail "no PASS line"
grep -Eq 'PASS  upright +[0-9.]+ deg' "$work/pass.txt" || fail "no measured tilt"
grep -q 'PASS  recording complete .*0 lost' "$work/pass.txt" || fail "recorder loss not reported"
grep -q 'PASS  run completed .*2.00 s simulated, simulator status 0, launcher status 0' "$work/pass.txt" || fail "run completion not reported"
grep -q 'runner-pass\] sim' "$work/pass.err" || fail "no progress line on stderr"
grep -q '<testsuite name="runner-pass" tests="4" failures="0"' "$work/all.xml" || fail "JUnit: $(cat "$work/all.xml")"
cmp -s "$work/all.xml" "$work/out/runner-pass/junit.xml" || fail "junit.xml in the run folder differs"
grep -q '"pass": true' "$work/out/runner-pass/report.json" || fail "report.json"
for p in overview stick_hit; do
  f=$work/out/runner-pass/plots/$p.png
  [ -f "$f" ] || fail "no $p.png"
  [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$p.png is not a PNG"
  [ "$(stat -c %s "$f")" -gt 10000 ] || fail "$p.png is only $(stat -c %s "$f") bytes"
done
[ ! -e "$work/out/runner-pass/recording.mcap" ] || fail "a passing run kept its recording"

# 2. Failing: the files stay and the report says how to repeat the run.
"$bin/ascento" scenario run "$work/fail.yaml" --out "$work/out" --no-progress > "$work/fail.txt" 2>&1
rc=$?
cat "$work/fail.txt"
[ $rc -eq 1 ] || fail "failing scenario exited $rc, not 1"
grep -q '^scenario runner-fail: FAIL' "$work/fail.txt" || fail "no FAIL line"
grep -Eq 'FAIL  drives 5 m +-?[0-9.e-]+ m +\(want > 5 m; [0-9.e-]+ m beyond \([0-9]+ % of the bound\)\)' "$work/fail.txt" || fail "failed criterion not reported with its value and how far beyond its bound"
grep -Eq 'PASS  upright' "$work/fail.txt" || fail "the other criteria are not reported"
grep -q "seed 5; kept in $work/out/runner-fail" "$work/fail.txt" || fail "seed and folder not named"
out=$work/out/runner-fail
[ -s "$out/recording.mcap" ] || fail "recording not kept"
"$bin/ascento" info "$out/recording.mcap" | grep -q 'rt/ground_truth' || fail "kept recording unreadable"
[ -s "$out/log/simulator.log" ] || fail "logs not kept"
[ -f "$out/plots/overview.png" ] || fail "plots not kept"
grep -q 'FAIL  drives 5 m' "$out/report.txt" || fail "report.txt"
grep -q '<failure message="measured .* m, want &gt; 5 m">' "$out/junit.xml" || fail "JUnit failure: $(cat "$out/junit.xml")"
repro=$(sed -n 's/^  reproduce: //p' "$work/fail.txt")
[ -n "$repro" ] || fail "no reproduce line"
hash1=$(grep -o '"state_hash": "[0-9a-f]*"' "$out/log/simulator.log")
mv "$out" "$work/first"
echo "reproducing: $repro"
eval "$repro --no-progress" > "$work/repro.txt" 2>&1
rc=$?
[ $rc -eq 1 ] || { cat "$work/repro.txt"; fail "reproduce command exited $rc"; }
grep -q "FAIL  drives 5 m" "$work/repro.txt" || fail "the reproduced run does not fail the same way"
grep -q "seed 5; kept in $out" "$work/repro.txt" || fail "the reproduced run has another seed or folder"
# Same seed, same file: the simulation itself is deterministic, but the operator's commands reach
# the supervisor on wall time, so the stack's run may differ by a step (reported, not asserted).
hash2=$(grep -o '"state_hash": "[0-9a-f]*"' "$out/log/simulator.log")
[ "$hash1" = "$hash2" ] && echo "reproduced bit for bit: $hash1" || echo "reproduced; simulator state differs: $hash1 vs $hash2"

# 3. A malformed file: nothing is launched.
sed -e 's/reduce: max_abs/reduce: maxabs/' "$work/pass.yaml" > "$work/bad.yaml"
"$bin/ascento" scenario run "$work/bad.yaml" --out "$work/out-bad" > "$work/bad.txt" 2>&1
rc=$?
cat "$work/bad.txt"
[ $rc -eq 2 ] || fail "bad file exited $rc, not 2"
grep -q "^$work/bad.yaml:14: scenario.criteria\[0\].reduce: must be" "$work/bad.txt" || fail "error without file:line"
[ ! -e "$work/out-bad" ] || fail "a bad file started a run"
rm -rf "$work"
echo "scenario runner end to end: ok"
