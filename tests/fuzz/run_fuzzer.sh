#!/usr/bin/env bash
# Fuzzes one harness for a bounded time on a copy of its seed corpus (the ctest Fuzz.<name>).
# New inputs and any crash stay in FINDINGS (the build folder), never in the source tree; a
# crash fails the test and prints the input's path and bytes, to be kept in the corpus once
# fixed. Prints libFuzzer's final statistics (executions, coverage) for the README's table.
# Usage: run_fuzzer.sh FUZZER CORPUS FINDINGS SECONDS [DICTIONARY]
set -euo pipefail
fuzzer=$1 corpus=$2 findings=$3 seconds=$4 dictionary=${5:-}
case $findings in */findings/*) rm -rf "$findings" ;; *) echo "run_fuzzer.sh: FINDINGS must be a build folder's findings/<name>, not $findings"; exit 1 ;; esac
mkdir -p "$findings/corpus" "$findings/crashes"
options=(-max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048
         -artifact_prefix="$findings/crashes/")
[ -n "$dictionary" ] && options+=(-dict="$dictionary")
status=0
"$fuzzer" "${options[@]}" "$findings/corpus" "$corpus" > "$findings/log.txt" 2>&1 || status=$?
grep -E '^stat::|^#[0-9]+[[:space:]]+DONE' "$findings/log.txt" || true
if [ "$status" -ne 0 ]; then
  tail -n 60 "$findings/log.txt"
  for crash in "$findings"/crashes/*; do
    [ -f "$crash" ] || continue
    echo "run_fuzzer.sh: crashing input $crash ($(stat -c %s "$crash") bytes):"
    od -A x -t x1z -v "$crash" | head -n 260  # 4 KiB: libFuzzer's default longest input
  done
  exit 1
fi
