#!/usr/bin/env bash
# The fuzz campaign (docs/fuzz.md): every parser under libFuzzer (ASan + UBSan, asserts on) for
# a stated number of executions. Not part of ctest (the default suite runs only the 20 s
# short runs of tests/fuzz/bridge and tests/fuzz/record).
#
#   deploy/launch/fuzz-campaign.sh [--runs N] [--out DIR] [--build DIR] [--only T[,T...]]
#                                  [--max-time S] [--jobs J] [--no-build] [--list] [--help]
#
#   --runs N      executions per target (libFuzzer -runs=N; default 1000000)
#   --out DIR     results (default out/fuzz-<UTC time>): campaign.json, campaign.md, logs/,
#                 corpus/<target>/ (the working corpus: a copy of the seeds plus what was found),
#                 artifacts/<target>/ (crash-*, timeout-*, oom-*, leak-* inputs)
#   --build DIR   the clang build (default build-fuzz next to the sources); configured here
#                 with CC=clang CXX=clang++ -DTELEOP_FUZZ_CAMPAIGN=ON and the instrumentation
#                 flags when it has no CMakeCache.txt
#   --only T,...  a subset of the targets (names as --list prints them)
#   --max-time S  also stop each target after S seconds (libFuzzer -max_total_time; default: none,
#                 so every target runs its N executions)
#   --jobs J      build parallelism (default 1: this is a 2-core machine)
#   --no-build    use the binaries as they are
#
# Each target runs with -runs=N -max_len=<per target> -timeout=10 -rss_limit_mb=2048, its
# dictionary, and stops at its first crash, timeout or OOM (the input is kept in artifacts/).
# Clang and libFuzzer's runtime are installed with apt when missing (needs root).
# Exit code: 0 nothing found, 1 a crash/timeout/OOM/leak in some target, 2 usage or set-up.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
campaign="$root/tests/fuzz/campaign"

# name | binary (relative to the build) | seed corpus (relative to the sources) | dictionary | max_len
targets_table() {
  cat <<EOF
fuzz_scenario_yaml|tests/fuzz/campaign/fuzz_scenario_yaml|tests/fuzz/campaign/corpus/fuzz_scenario_yaml|tests/fuzz/campaign/dict/fuzz_scenario_yaml.dict|16384
fuzz_qos_yaml|tests/fuzz/campaign/fuzz_qos_yaml|tests/fuzz/campaign/corpus/fuzz_qos_yaml|tests/fuzz/campaign/dict/fuzz_qos_yaml.dict|8192
fuzz_link_profile_yaml|tests/fuzz/campaign/fuzz_link_profile_yaml|tests/fuzz/campaign/corpus/fuzz_link_profile_yaml|tests/fuzz/campaign/dict/fuzz_link_profile_yaml.dict|8192
fuzz_monitor_yaml|tests/fuzz/campaign/fuzz_monitor_yaml|tests/fuzz/campaign/corpus/fuzz_monitor_yaml|tests/fuzz/campaign/dict/fuzz_monitor_yaml.dict|8192
fuzz_calibration_yaml|tests/fuzz/campaign/fuzz_calibration_yaml|tests/fuzz/campaign/corpus/fuzz_calibration_yaml|tests/fuzz/campaign/dict/fuzz_calibration_yaml.dict|4096
fuzz_rig_yaml|tests/fuzz/campaign/fuzz_rig_yaml|tests/fuzz/campaign/corpus/fuzz_rig_yaml|tests/fuzz/campaign/dict/fuzz_rig_yaml.dict|4096
fuzz_delay_trace|tests/fuzz/campaign/fuzz_delay_trace|tests/fuzz/campaign/corpus/fuzz_delay_trace||4096
fuzz_natnet_modeldef|tests/fuzz/campaign/fuzz_natnet_modeldef|tests/fuzz/campaign/corpus/fuzz_natnet_modeldef|tests/fuzz/campaign/dict/fuzz_natnet_modeldef.dict|4096
fuzz_sample_validation|tests/fuzz/campaign/fuzz_sample_validation|tests/fuzz/campaign/corpus/fuzz_sample_validation||4096
fuzz_cli_overrides|tests/fuzz/campaign/fuzz_cli_overrides|tests/fuzz/campaign/corpus/fuzz_cli_overrides|tests/fuzz/campaign/dict/fuzz_cli_overrides.dict|2048
fuzz_bridge_deframer|tests/fuzz/bridge/fuzz_bridge_deframer|tests/fuzz/bridge/corpus/deframer||1024
fuzz_bridge_natnet|tests/fuzz/bridge/fuzz_bridge_natnet|tests/fuzz/bridge/corpus/natnet||2048
fuzz_mcap_reader|tests/fuzz/record/fuzz_mcap_reader|tests/fuzz/record/corpus||16384
EOF
}

runs=1000000
out="$root/out/fuzz-$(date -u +%Y%m%d-%H%M%S)"
build="$root/build-fuzz"
only=""
max_time=0
jobs=1
do_build=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --max-time) max_time="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --list) targets_table | cut -d'|' -f1; exit 0 ;;
    -h|--help) sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fuzz-campaign.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[0-9]+$ && "$runs" -gt 0 ]] || { echo "fuzz-campaign.sh: --runs needs a positive integer" >&2; exit 2; }
[[ "$max_time" =~ ^[0-9]+$ ]] || { echo "fuzz-campaign.sh: --max-time needs seconds" >&2; exit 2; }
selected=()
while IFS= read -r line; do
  name="${line%%|*}"
  if [[ -z "$only" || ",$only," == *",$name,"* ]]; then selected+=("$line"); fi
done < <(targets_table)
if [[ -n "$only" ]]; then
  IFS=, read -r -a want <<<"$only"
  for w in "${want[@]}"; do
    targets_table | cut -d'|' -f1 | grep -qx "$w" || { echo "fuzz-campaign.sh: unknown target $w (--list)" >&2; exit 2; }
  done
fi

# --- clang and libFuzzer's runtime
fuzzer_rt() { ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a 2>/dev/null | head -1; }
if ! command -v clang >/dev/null || ! command -v clang++ >/dev/null || [[ -z "$(fuzzer_rt)" ]]; then
  if [[ $EUID -ne 0 ]]; then
    echo "fuzz-campaign.sh: clang or libFuzzer's runtime is missing; as root: apt-get install -y clang libclang-rt-14-dev" >&2
    exit 2
  fi
  echo "fuzz-campaign.sh: installing clang and libclang-rt-14-dev"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-14-dev
fi

# --- the campaign build
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
if [[ $do_build -eq 1 ]]; then
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    CC=clang CXX=clang++ cmake -G Ninja -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_C_FLAGS=$san" "-DCMAKE_CXX_FLAGS=$san" \
      "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
      -DTELEOP_FUZZ_CAMPAIGN=ON -DTELEOP_BUILD_BENCH=OFF
  elif ! grep -q '^TELEOP_FUZZ_CAMPAIGN:BOOL=ON' "$build/CMakeCache.txt"; then
    echo "fuzz-campaign.sh: $build is not a campaign build (TELEOP_FUZZ_CAMPAIGN=ON); choose another --build" >&2
    exit 2
  fi
  nice -n 10 cmake --build "$build" --target fuzz_campaign -j "$jobs"
fi

mkdir -p "$out/logs" "$out/corpus" "$out/artifacts"
# A 16 MiB quarantine (default 256) and 8-frame allocation stacks: 2-3x the executions per second
# on the YAML targets (their allocations otherwise cycle through fresh pages); use-after-free is
# still caught within the last 16 MiB freed.
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:symbolize=1:quarantine_size_mb=16:malloc_context_size=8}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}"

# --- runs
rows=()
found_any=0
for line in "${selected[@]}"; do
  IFS='|' read -r name bin seeds dict max_len <<<"$line"
  exe="$build/$bin"
  [[ -x "$exe" ]] || { echo "fuzz-campaign.sh: $exe missing (build the fuzz_campaign target)" >&2; exit 2; }
  work="$out/corpus/$name"
  art="$out/artifacts/$name"
  mkdir -p "$work" "$art"
  cp -r "$root/$seeds/." "$work/"
  args=(-runs="$runs" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$art/")
  [[ -n "$dict" ]] && args+=(-dict="$root/$dict")
  [[ "$max_time" -gt 0 ]] && args+=(-max_total_time="$max_time")
  log="$out/logs/$name.log"
  echo "== $name: ${args[*]} $work"
  t0=$(date +%s.%N)
  rc=0
  # (the braces keep bash's own "Aborted" line for a crashing target out of the output)
  { nice -n 10 "$exe" "${args[@]}" "$work" >"$log" 2>&1 </dev/null || rc=$?; } 2>/dev/null
  t1=$(date +%s.%N)
  wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.0f", b - a }')
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  corpus=$(find "$work" -type f | wc -l)
  crashes=$(find "$art" -name 'crash-*' -o -name 'leak-*' | wc -l)
  timeouts=$(find "$art" -name 'timeout-*' | wc -l)
  ooms=$(find "$art" -name 'oom-*' | wc -l)
  [[ -n "$execs" ]] || execs=0
  [[ -n "$eps" ]] || eps=0
  # A run that died without an artifact (e.g. a failing initial corpus) still counts as a finding.
  if [[ $rc -ne 0 && $((crashes + timeouts + ooms)) -eq 0 ]]; then crashes=1; fi
  [[ $((crashes + timeouts + ooms)) -gt 0 ]] && found_any=1
  rows+=("$name|$execs|$eps|$wall|$corpus|${cov:-0}|${ft:-0}|$crashes|$timeouts|$ooms|$rc")
  printf '   %s executions, %s exec/s, %s s, corpus %s, cov %s, crashes %s, timeouts %s, OOMs %s\n' \
    "$execs" "$eps" "$wall" "$corpus" "${cov:-0}" "$crashes" "$timeouts" "$ooms"
done

# --- table, campaign.md, campaign.json
host="$(uname -n) ($(nproc) cores, $(. /etc/os-release && echo "$PRETTY_NAME"), $(clang --version | head -1))"
date_utc="$(date -u +%Y-%m-%dT%H:%M:%SZ)"
{
  echo "Fuzz campaign, $date_utc, $host; --runs $runs"
  echo
  printf '| %-24s | %12s | %8s | %8s | %7s | %6s | %7s | %18s |\n' target executions exec/s "wall [s]" corpus cov ft "crash/timeout/OOM"
  printf '|%s|%s|%s|%s|%s|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..26})" "$(printf -- '-%.0s' {1..14})" \
    "$(printf -- '-%.0s' {1..10})" "$(printf -- '-%.0s' {1..10})" "$(printf -- '-%.0s' {1..9})" \
    "$(printf -- '-%.0s' {1..8})" "$(printf -- '-%.0s' {1..9})" "$(printf -- '-%.0s' {1..20})"
  for r in "${rows[@]}"; do
    IFS='|' read -r name execs eps wall corpus cov ft cr to om rc <<<"$r"
    printf '| %-24s | %12s | %8s | %8s | %7s | %6s | %7s | %18s |\n' "$name" "$execs" "$eps" "$wall" "$corpus" "$cov" "$ft" \
      "$cr/$to/$om of $execs"
  done
} | tee "$out/campaign.md"
{
  printf '{\n  "date": "%s",\n  "host": "%s",\n  "runs_requested": %s,\n  "max_time_s": %s,\n  "targets": [\n' \
    "$date_utc" "${host//\"/\'}" "$runs" "$max_time"
  n=0
  for r in "${rows[@]}"; do
    IFS='|' read -r name execs eps wall corpus cov ft cr to om rc <<<"$r"
    [[ $n -gt 0 ]] && printf ',\n'
    printf '    {"target": "%s", "executions": %s, "exec_per_s": %s, "wall_s": %s, "corpus": %s, "cov": %s, "ft": %s, "crashes": %s, "timeouts": %s, "ooms": %s, "exit_code": %s, "log": "logs/%s.log", "artifacts": "artifacts/%s"}' \
      "$name" "$execs" "$eps" "$wall" "$corpus" "$cov" "$ft" "$cr" "$to" "$om" "$rc" "$name" "$name"
    n=$((n + 1))
  done
  printf '\n  ]\n}\n'
} >"$out/campaign.json"
echo
echo "results: $out (campaign.json, campaign.md, logs/, artifacts/)"
exit $((found_any ? 1 : 0))
