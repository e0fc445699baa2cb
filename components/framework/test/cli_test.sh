#!/usr/bin/env bash
# The ascento command: lists discovered subcommands, refuses unknown ones, runs the demo.
set -u
bin=$1
fail() { echo "FAIL: $*"; exit 1; }
out=$("$bin/ascento" --help) || fail "ascento --help exited $?"
echo "$out" | grep -q "demo .*ping and pong" || fail "demo not listed: $out"
"$bin/ascento" frobnicate >/dev/null 2>&1; rc=$?
[ $rc = 64 ] || fail "unknown subcommand exited $rc, want 64"
"$bin/ascento" help demo | grep -q "usage: ascento demo" || fail "no help for demo"
# A subcommand dropped beside ascento is discovered.
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cp "$bin/ascento" "$tmp/"
printf '#!/bin/sh\n[ "$1" = --summary ] && echo "a test subcommand" && exit 0\necho ran "$@"\n' > "$tmp/ascento-probe"
chmod +x "$tmp/ascento-probe"
"$tmp/ascento" --help | grep -q "probe .*a test subcommand" || fail "probe not discovered"
[ "$("$tmp/ascento" probe x y)" = "ran x y" ] || fail "probe not run with its arguments"
out=$("$bin/ascento" demo --count 300) || fail "demo exited $?: $out"
echo "$out" | grep -q "round trips        300 (content errors 0, order errors 0)" || fail "demo report: $out"
echo "$out" | grep -q "clean shutdown     ping 0, pong 0" || fail "demo shutdown: $out"
echo "PASS"
