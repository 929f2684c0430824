#!/usr/bin/env bash
# Peak resident memory and wall time of `railtwin identify --data` (default method dp, sigma on,
# lambda auto) on simulator runs written as Parquet records of the given lengths (default scenario,
# 2 kHz), with the channel map of `railtwin channels template`; /usr/bin/time -v.
# Usage: scripts/bench_identify_rss.sh [DURATION_S ...]   (default: 10 60 300)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=target/release/railtwin
[ -x "$BIN" ] || cargo build --release --bin railtwin
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$BIN" channels template --out "$TMP/channels.toml"
durations=("$@")
[ ${#durations[@]} -gt 0 ] || durations=(10 60 300)
for d in "${durations[@]}"; do
    "$BIN" simulate --duration-s "$d" --format parquet --out "$TMP/run$d" >/dev/null 2>&1
    /usr/bin/time -v "$BIN" identify --data "$TMP/run$d/sensors.parquet" --channels "$TMP/channels.toml" \
        --out "$TMP/id$d" >/dev/null 2>"$TMP/time$d.txt"
    rss=$(awk '/Maximum resident set size/ {print $6}' "$TMP/time$d.txt")
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$TMP/time$d.txt")
    samples=$(awk -v d="$d" 'BEGIN {printf "%d", d * 2000}')
    echo "$d s record ($samples samples): peak RSS $rss kB, wall $wall"
    rm -rf "$TMP/run$d" "$TMP/id$d"
done
