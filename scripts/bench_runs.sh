#!/usr/bin/env bash
# The paced, alternated runs behind the BENCHMARKS.md figures that are not criterion's.
#
#   scripts/bench_runs.sh bench [BIN ...]   `BIN bench --backend cpu --sizes $SIZES --repeats $REPEATS`:
#                                            evals/s per size, median over the rounds
#   scripts/bench_runs.sh plan  [BIN ...]   `BIN plan --population 200 --iterations 200 --backend cpu
#                                            --no-plots` (the paper run, files written): wall and CPU
#                                            time (user + sys of the process), median; PLOTS=1
#                                            keeps the default pictures
#
# BIN defaults to target/release/trajswarm (build it with `cargo build --release`). With several
# binaries (say the builds before and after a change, copied aside), every round runs each once
# in turn, so that they share the machine's state: on the shared 2-core machine only such
# alternated ratios are solid (BENCHMARKS.md, "Noise"). Each run follows a pause of $PAUSE
# seconds, since the hypervisor's steal time grows over a burst of runs; the hypervisor steal
# and the user time of the whole machine over all rounds (from /proc/stat) are printed at the end.
#
# RAYON_NUM_THREADS=1 gives the one-thread figures.
#
# Environment: ROUNDS (default 6 for bench, 5 for plan), PAUSE (15 s for bench, 2 s for plan),
# SIZES (200,2000,20000), REPEATS (3).
set -euo pipefail

mode=${1:?usage: scripts/bench_runs.sh bench|plan [BIN ...]}
shift
bins=("$@")
[ ${#bins[@]} -gt 0 ] || bins=(target/release/trajswarm)
case $mode in
  bench) ROUNDS=${ROUNDS:-6} PAUSE=${PAUSE:-15} ;;
  plan) ROUNDS=${ROUNDS:-5} PAUSE=${PAUSE:-2} ;;
  *) echo "unknown mode $mode (bench or plan)" >&2; exit 2 ;;
esac
SIZES=${SIZES:-200,2000,20000}
plots=--no-plots
[ "${PLOTS:-0}" = 1 ] && plots=
REPEATS=${REPEATS:-3}
for b in "${bins[@]}"; do
  [ -x "$b" ] || { echo "$b: not an executable (cargo build --release?)" >&2; exit 2; }
done

# Hypervisor steal and user time of all CPUs so far [clock ticks].
ticks() { awk '/^cpu / { print $9, $2 }' /proc/stat; }
read -r steal0 user0 < <(ticks)

results=$(mktemp)
work=$(mktemp -d)
trap 'rm -rf "$results" "$work"' EXIT

# One run of binary $1 in round $2, appending "binary key value" lines to $results.
run_once() {
  local b=$1 round=$2
  case $mode in
    bench)
      "$b" bench --backend cpu --sizes "$SIZES" --repeats "$REPEATS" |
        awk -v bin="$b" -F'|' '$1 ~ /^ *[0-9]+ *$/ { split($2, c, " "); printf "%s %d-particles-evals/s %s\n", bin, $1, c[1] }' |
        tee -a "$results" | sed "s/^/round $round: /"
      ;;
    plan)
      local t
      t=$({ TIMEFORMAT='%R %U %S'; time "$b" plan --population 200 --iterations 200 --backend cpu $plots --out "$work/out" >/dev/null 2>&1; } 2>&1)
      read -r real user sys <<<"$t"
      awk -v b="$b" -v r="$real" -v u="$user" -v s="$sys" 'BEGIN { printf "%s wall-s %s\n%s cpu-s %.3f\n", b, r, b, u + s }' |
        tee -a "$results" | sed "s/^/round $round: /"
      ;;
  esac
}

for round in $(seq "$ROUNDS"); do
  for b in "${bins[@]}"; do
    sleep "$PAUSE"
    run_once "$b" "$round"
  done
done

echo
echo "median over $ROUNDS rounds:"
sort -k1,1 -k2,2 -k3,3g "$results" | awk '
  function flush() { if (n) printf "  %s %s: %s (min %s, max %s)\n", key1, key2, (n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2), v[1], v[n] }
  { if ($1 != key1 || $2 != key2) { flush(); key1 = $1; key2 = $2; n = 0 } v[++n] = $3 }
  END { flush() }'
read -r steal1 user1 < <(ticks)
hz=$(getconf CLK_TCK)
echo "whole machine over the runs: hypervisor steal $(( (steal1 - steal0) / hz )) s, user $(( (user1 - user0) / hz )) s"
