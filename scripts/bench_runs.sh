#!/usr/bin/env bash
# The paced, alternated runs behind the BENCHMARKS.md timings that are not criterion's.
#
#   scripts/bench_runs.sh bench [BIN ...]   `BIN bench --backend cpu --sizes $SIZES --repeats $REPEATS`:
#                                            evals/s per size, median over the rounds
#   scripts/bench_runs.sh plan  [BIN ...]   `BIN plan --backend cpu --no-plots $PLAN_ARGS` (the
#                                            default budgeted search, 40,000 evaluations, files
#                                            written): wall and CPU time (user + sys of the
#                                            process), median
#   scripts/bench_runs.sh paper [BIN ...]   `BIN plan --paper --backend cpu --no-plots $PAPER_ARGS`
#                                            (the paper run, 200 × 200 = 40,200 evaluations):
#                                            wall and CPU time, median
#   scripts/bench_runs.sh many  [BIN ...]   the shipped scenarios (scenarios/*.toml) × $K planned
#                                            together, `BIN plan --backend cpu --no-plots
#                                            $PLAN_ARGS FILE…` (planner::plan_many), against the
#                                            same files planned one `plan` each in turn; the two
#                                            alternate in each round (odd rounds together first):
#                                            wall and CPU time of each, median
#
# PLOTS=1 keeps the default pictures in `plan` and `paper`. BIN defaults to
# target/release/trajswarm (build it with `cargo build --release`). With several binaries (say
# the builds before and after a change, copied aside), every round runs each once in turn, so
# that they share the machine's state: on the shared 2-core machine only such alternated ratios
# are solid (BENCHMARKS.md, "Noise"). Each run follows a pause of $PAUSE seconds, since the
# hypervisor's steal time grows over a burst of runs; the hypervisor steal and the user time of
# the whole machine over all rounds (from /proc/stat) are printed at the end.
#
# A run that fails stops the script with the run's exit status and its own stderr. The medians
# are printed as `  BIN KEY: MEDIAN (min MIN, max MAX)`, KEY one of `N-particles-evals/s`,
# `wall-s`, `cpu-s` (scripts/figures.sh reads them).
#
# RAYON_NUM_THREADS=1 gives the one-thread figures.
#
# Environment: ROUNDS (default 6 for bench, 5 for plan and paper), PAUSE (15 s for bench, 2 s
# for plan and paper), SIZES (200,2000,20000), REPEATS (3), PLAN_ARGS and PAPER_ARGS (extra
# `plan` options, e.g. `--budget 2000` or `--population 20 --iterations 10` for a smoke run).
set -euo pipefail

mode=${1:?usage: scripts/bench_runs.sh bench|plan|paper [BIN ...]}
shift
bins=("$@")
[ ${#bins[@]} -gt 0 ] || bins=(target/release/trajswarm)
case $mode in
  bench) ROUNDS=${ROUNDS:-6} PAUSE=${PAUSE:-15} ;;
  plan | paper | many) ROUNDS=${ROUNDS:-5} PAUSE=${PAUSE:-2} ;;
  *) echo "unknown mode $mode (bench, plan, paper or many)" >&2; exit 2 ;;
esac
SIZES=${SIZES:-200,2000,20000}
plots=(--no-plots)
[ "${PLOTS:-0}" = 1 ] && plots=()
REPEATS=${REPEATS:-3}
read -r -a plan_args <<<"${PLAN_ARGS:-}"
read -r -a paper_args <<<"${PAPER_ARGS:-}"
for b in "${bins[@]}"; do
  [ -x "$b" ] || { echo "$b: not an executable (cargo build --release?)" >&2; exit 2; }
done

# Hypervisor steal and user time of all CPUs so far [clock ticks].
ticks() { awk '/^cpu / { print $9, $2 }' /proc/stat; }
read -r steal0 user0 < <(ticks)

results=$(mktemp)
work=$(mktemp -d)
trap 'rm -rf "$results" "$work"' EXIT

exec 3>&2
# Appends "binary KEY-wall-s" and "binary KEY-cpu-s" of the run timed in $work/time to $results.
record_time() {
  local b=$1 key=$2 round=$3 real user sys
  read -r real user sys <"$work/time"
  awk -v b="$b" -v k="$key" -v r="$real" -v u="$user" -v s="$sys" \
    'BEGIN { printf "%s %s-wall-s %s\n%s %s-cpu-s %.3f\n", b, k, r, b, k, u + s }' |
    tee -a "$results" | sed "s/^/round $round: /"
}

# The files of `many`: scenarios/*.toml, $K times.
many_files=()
if [ "$mode" = many ]; then
  for _ in $(seq "${K:-3}"); do many_files+=(scenarios/*.toml); done
fi

# Runs "$@" with its stdout in $work/stdout and its stderr in $work/stderr; a failure prints
# the command, its stderr and stops the script with its exit status.
checked() {
  local rc=0
  "$@" >"$work/stdout" 2>"$work/stderr" || rc=$?
  if [ "$rc" != 0 ]; then
    cat "$work/stderr" >&3
    echo "bench_runs.sh $mode: \`$*\` failed with exit status $rc" >&3
    exit "$rc"
  fi
}

# One run of binary $1 in round $2, appending "binary key value" lines to $results.
run_once() {
  local b=$1 round=$2 before lines real user sys
  case $mode in
    bench)
      checked "$b" bench --backend cpu --sizes "$SIZES" --repeats "$REPEATS"
      before=$(wc -l <"$results")
      awk -v bin="$b" -F'|' '$1 ~ /^ *[0-9]+ *$/ { split($2, c, " "); printf "%s %d-particles-evals/s %s\n", bin, $1, c[1] }' "$work/stdout" |
        tee -a "$results" | sed "s/^/round $round: /"
      lines=$(($(wc -l <"$results") - before))
      if [ "$lines" = 0 ]; then
        cat "$work/stdout" >&2
        echo "bench_runs.sh bench: no evals/s rows in the output of $b bench (above)" >&2
        exit 1
      fi
      ;;
    plan | paper)
      local -a args=(plan --backend cpu "${plots[@]}" --out "$work/out")
      if [ "$mode" = paper ]; then
        args+=(--paper "${paper_args[@]}")
      else
        args+=("${plan_args[@]}")
      fi
      # `time` writes real, user and sys of the run to $work/time; the run's own stderr, on a
      # failure, goes to the script's stderr (fd 3).
      { TIMEFORMAT='%R %U %S'; time checked "$b" "${args[@]}"; } 2>"$work/time"
      read -r real user sys <"$work/time"
      awk -v b="$b" -v r="$real" -v u="$user" -v s="$sys" 'BEGIN { printf "%s wall-s %s\n%s cpu-s %.3f\n", b, r, b, u + s }' |
        tee -a "$results" | sed "s/^/round $round: /"
      ;;
    many)
      local -a args=(plan --backend cpu "${plots[@]}" "${plan_args[@]}")
      local order=(together sequential)
      [ $((round % 2)) = 0 ] && order=(sequential together)
      for how in "${order[@]}"; do
        sleep "$PAUSE"
        TIMEFORMAT='%R %U %S'
        if [ "$how" = together ]; then
          { time checked "$b" "${args[@]}" "${many_files[@]}" --out "$work/together"; } 2>"$work/time"
        else
          { time for f in "${many_files[@]}"; do checked "$b" "${args[@]}" "$f" --out "$work/one"; done; } 2>"$work/time"
        fi
        record_time "$b" "$how" "$round"
      done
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
