#!/usr/bin/env bash
# The one source of the headline figures that README.md and BENCHMARKS.md quote.
#
#   scripts/figures.sh            the full run (slow: 14 minutes on the shared 2-core
#                                 machine, the 4,000,000-evaluation run alone several minutes):
#                                 writes $FIGURES (default BENCHMARKS.json) with the commit, the
#                                 machine (CPU model, AVX-512 or AVX2), the date, the deterministic
#                                 figures at the full settings and at the smoke settings, and the
#                                 timings
#   scripts/figures.sh --smoke    CI's smoke mode (seconds, after the build): every benchmark script mode
#                                 and study example at a tiny size, so that none can rot, and
#                                 the deterministic figures at the smoke settings compared
#                                 exactly with those in $FIGURES; writes nothing
#   scripts/figures.sh --check    the full settings' deterministic figures compared exactly with
#                                 $FIGURES (slow; no timings); writes nothing
#   scripts/figures.sh --timings  the timings alone (several minutes), replacing those in
#                                 $FIGURES with their own commit, machine and date
#
# The timings object carries the commit, machine and dates of its own measurement
# (`timings.measured`), since `--timings` can renew it without the deterministic part.
#
# Deterministic figures (the same on every run and every number of threads, hence compared
# exactly): the hypervolume of the default front at 40,000, 400,000 and 4,000,000 evaluations
# and of the paper's algorithm (`examples/front_quality.rs`), the S3 excess of sampled members
# over the best reachable at their own T and S2 (the same example), the capped runs below the
# paper's B and C (`examples/capped_study.rs`), IGD on ZDT1-3, ZDT6 and DTLZ2
# (`trajswarm plan --problem P --population 100 --budget 25100`) and the optimiser study
# (`examples/mopso_study.rs`). Timings (`scripts/bench_runs.sh`: throughput, the default and the
# paper run's wall) are recorded but never compared: on a shared machine they are noise.
#
# Any command that fails stops the script with its exit status, after its own message. Needs
# cargo and jq. Environment: FIGURES (the figures file).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=full
case ${1:-} in
  "") ;;
  --smoke) mode=smoke ;;
  --check) mode=check ;;
  --timings) mode=timings ;;
  *) echo "usage: scripts/figures.sh [--smoke | --check | --timings]" >&2; exit 2 ;;
esac
FIGURES=${FIGURES:-BENCHMARKS.json}
command -v jq >/dev/null || { echo "figures.sh: needs jq (apt-get install jq)" >&2; exit 2; }
if [ "$mode" != full ] && ! [ -f "$FIGURES" ]; then
  echo "figures.sh: $FIGURES is missing (scripts/figures.sh writes it)" >&2
  exit 2
fi

examples=(front_quality capped_study mopso_study kernel_cpu_time archive_cpu_time)
echo "== cargo build --release (trajswarm and the study examples)" >&2
cargo build --release --quiet --bin trajswarm "${examples[@]/#/--example=}"
bin=target/release/trajswarm
ex=target/release/examples

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Prints the command and runs it, its stdout into $work/last.out (stderr as it comes).
step() {
  echo "== $*" >&2
  "$@" >"$work/last.out"
}

# The deterministic figures of one size ("full" or "smoke") as one JSON object on stdout.
deterministic() {
  local size=$1 records="$work/records-$1.jsonl"
  : >"$records"
  export STUDY_JSON=$records
  local budgets cap_budget sample seeds hv4m=() capped_seeds capped_cfg igd_pop igd_budget
  if [ "$size" = full ]; then
    budgets=40000,400000 cap_budget=200000 sample=12 seeds=1,2,3
    hv4m=(4000000 1 0 200000 refined)
    capped_seeds=10 capped_cfg="" igd_pop=100 igd_budget=25100
  else
    budgets=3000 cap_budget=2000 sample=2 seeds=1
    capped_seeds=1 capped_cfg="iterations = 10" igd_pop=20 igd_budget=1000
  fi
  # The default search at each budget, HV and the sampled members' excess, seeds 1-3 (smoke: 1).
  step "$ex/front_quality" "$budgets" "$seeds" "$sample" "$cap_budget" refined
  # The paper's algorithm (200 × 200 whatever the size): its excess on seed 1, HV on the others.
  step "$ex/front_quality" 40000 1 "$sample" "$cap_budget" paper
  if [ "$size" = full ]; then
    step "$ex/front_quality" 40000 2,3 0 "$cap_budget" paper
    step "$ex/front_quality" "${hv4m[@]}"
  fi
  STUDY_CFG=$capped_cfg step "$ex/capped_study" "$capped_seeds"
  if [ "$size" = full ]; then
    step "$ex/mopso_study" zdt 5
  else
    STUDY_CFG=$capped_cfg step "$ex/capped_study" members
    STUDY_CFG=$capped_cfg step "$ex/mopso_study" paper 1
    step "$ex/mopso_study" zdt 1
  fi
  unset STUDY_JSON
  local p s igd
  for p in zdt1 zdt2 zdt3 zdt6 dtlz2; do
    for s in ${seeds//,/ }; do
      step "$bin" plan --problem "$p" --population "$igd_pop" --budget "$igd_budget" --seed "$s" \
        --backend cpu --no-plots --out "$work/igd"
      igd=$(jq -e '.igd' "$work/igd/front.json") || {
        echo "figures.sh: no igd in $work/igd/front.json" >&2
        exit 1
      }
      jq -cn --arg p "$p" --argjson s "$s" --argjson n "$igd_pop" --argjson b "$igd_budget" \
        --argjson igd "$igd" \
        '{study: "igd", problem: $p, seed: $s, population: $n, budget: $b, igd: $igd}' >>"$records"
    done
  done
  # Timings out of the deterministic part; grouped by study, in the order run.
  jq -s 'map(del(.wall_s)) | group_by(.study) | map({key: .[0].study, value: map(del(.study))})
    | from_entries' "$records"
}

# The timings of the full run (or, in smoke mode, every bench_runs.sh mode at a tiny size).
timings() {
  local size=$1 out="$work/timings.txt"
  : >"$out"
  if [ "$size" = full ]; then
    echo "== scripts/bench_runs.sh bench | plan | paper (paced; several minutes)" >&2
    scripts/bench_runs.sh bench "$bin" | tee -a "$out" >&2
    # plan and paper print the same keys (wall-s, cpu-s): each gets its own prefix.
    scripts/bench_runs.sh plan "$bin" | sed 's/ \(wall-s\|cpu-s\)/ plan-\1/' | tee -a "$out" >&2
    scripts/bench_runs.sh paper "$bin" | sed 's/ \(wall-s\|cpu-s\)/ paper-\1/' | tee -a "$out" >&2
    PLOTS=1 ROUNDS=3 scripts/bench_runs.sh plan "$bin" | sed 's/ \(wall-s\|cpu-s\)/ plan-plots-\1/' |
      tee -a "$out" >&2
  else
    ROUNDS=1 PAUSE=0 SIZES=64 REPEATS=1 scripts/bench_runs.sh bench "$bin" | tee -a "$out" >&2
    ROUNDS=1 PAUSE=0 PLAN_ARGS="--budget 1000" scripts/bench_runs.sh plan "$bin" | tee -a "$out" >&2
    ROUNDS=1 PAUSE=0 PAPER_ARGS="--population 20 --iterations 5" scripts/bench_runs.sh paper "$bin" |
      tee -a "$out" >&2
    PLOTS=1 ROUNDS=1 PAUSE=0 PLAN_ARGS="--budget 1000" scripts/bench_runs.sh plan "$bin" >&2
    step "$ex/kernel_cpu_time" 1000
    step "$ex/archive_cpu_time" 2000
  fi
  # "  BIN KEY: MEDIAN (min MIN, max MAX)" lines into {KEY: {median, min, max}}.
  awk '/^  .* .*: [0-9.e+-]+ \(min / { sub(":", "", $2); sub(",", "", $5); sub(")", "", $7);
         printf "{\"%s\": {\"median\": %s, \"min\": %s, \"max\": %s}}\n", $2, $3, $5, $7 }' "$out" |
    jq -s 'add // {}'
}

machine() {
  local flags simd
  flags=$(grep -m1 '^flags' /proc/cpuinfo || true)
  simd=none
  case " $flags " in *" avx2 "*) simd=AVX2 ;; esac
  case " $flags " in *" avx512f "*) simd=AVX-512 ;; esac
  jq -n --arg cpu "$(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')" \
    --argjson cores "$(nproc)" --arg simd "$simd" --arg load "$(cut -d' ' -f1-3 /proc/loadavg)" \
    '{cpu: $cpu, cores: $cores, simd: $simd, load_average_at_start: $load}'
}

# Exact comparison of a fresh deterministic object with the file's; a difference fails.
compare() {
  local size=$1 fresh=$2
  if diff <(jq -S ".deterministic.$size" "$FIGURES") <(jq -S . "$fresh") >"$work/diff"; then
    echo "figures.sh: the $size deterministic figures match $FIGURES exactly" >&2
  else
    cat "$work/diff" >&2
    echo "figures.sh: the $size deterministic figures differ from $FIGURES (diff above: < file, > fresh run)" >&2
    exit 1
  fi
}

commit=$(git rev-parse HEAD)
dirty=false
git diff --quiet HEAD -- src Cargo.toml Cargo.lock examples scenarios data || dirty=true
# jq: the throughput against the reference of 60,000 evals/s (20,000 particles).
with_target='def with_target: . + {evals_per_s_target: 60000}
  | .throughput_to_target = (if .["20000-particles-evals/s"] then .["20000-particles-evals/s"].median / 60000 else null end);'

case $mode in
  timings)
    tstarted=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    machine >"$work/machine.json"
    timings full >"$work/timings.json"
    jq --arg commit "$commit" --argjson dirty "$dirty" --arg tstarted "$tstarted" \
      --arg finished "$(date -u +%Y-%m-%dT%H:%M:%SZ)" --arg load "$(cut -d' ' -f1-3 /proc/loadavg)" \
      --slurpfile machine "$work/machine.json" --slurpfile timings "$work/timings.json" \
      "$with_target"'
      .timings = ($timings[0] | with_target
        | .measured = {commit: $commit, uncommitted_changes_to_code: $dirty, started: $tstarted,
            finished: $finished, machine: ($machine[0] + {load_average_at_end: $load})})' \
      "$FIGURES" >"$work/figures.json"
    mv "$work/figures.json" "$FIGURES"
    echo "figures.sh: renewed the timings in $FIGURES" >&2
    ;;
  smoke)
    deterministic smoke >"$work/smoke.json"
    timings smoke >/dev/null
    compare smoke "$work/smoke.json"
    ;;
  check)
    deterministic full >"$work/full.json"
    compare full "$work/full.json"
    ;;
  full)
    started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    machine >"$work/machine.json"
    deterministic smoke >"$work/smoke.json"
    deterministic full >"$work/full.json"
    tstarted=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    timings full >"$work/timings.json"
    jq -n --arg commit "$commit" --argjson dirty "$dirty" --arg started "$started" \
      --arg finished "$(date -u +%Y-%m-%dT%H:%M:%SZ)" --arg load "$(cut -d' ' -f1-3 /proc/loadavg)" \
      --slurpfile machine "$work/machine.json" --slurpfile smoke "$work/smoke.json" \
      --slurpfile full "$work/full.json" --slurpfile timings "$work/timings.json" \
      --arg tstarted "$tstarted" "$with_target"'
      {
        generated_by: "scripts/figures.sh",
        commit: $commit,
        uncommitted_changes_to_code: $dirty,
        date: {started: $started, finished: $finished},
        machine: ($machine[0] + {load_average_at_end: $load}),
        note: "deterministic: the same on every run (scripts/figures.sh --smoke and --check compare them exactly); timings: one run on the machine named, shared with other jobs, so noisy",
        deterministic: {full: $full[0], smoke: $smoke[0]},
        timings: ($timings[0] | with_target
          | .measured = {commit: $commit, uncommitted_changes_to_code: $dirty, started: $tstarted,
              finished: $finished, machine: ($machine[0] + {load_average_at_end: $load})})
      }' >"$work/figures.json"
    mv "$work/figures.json" "$FIGURES"
    echo "figures.sh: wrote $FIGURES" >&2
    ;;
esac
