#!/usr/bin/env bash
# Runs a command that must fail as bad input: exit status 2 and MESSAGE in its output.
# Usage: expect_exit2.sh MESSAGE COMMAND [ARGS...]
msg=$1
shift
out=$("$@" 2>&1)
rc=$?
if [ "$rc" -ne 2 ]; then
  echo "$out"
  echo "exit status $rc, expected 2"
  exit 1
fi
grep -qF -- "$msg" <<<"$out" || { echo "$out"; echo "missing: $msg"; exit 1; }
echo "exit status 2 with: $msg"
