#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (docs/reliability.md "Fuzzing").
#   scripts/fuzz.sh SECONDS [TARGET...]    default: every target, one after the other
# Configures and builds build-fuzz/ with clang-14 (-DIL_FUZZ=ON: ASan + UBSan + libFuzzer, no
# torch, no Python), copies each target's seed corpus tests/fuzz/corpus/<target>/ to a working
# corpus build-fuzz/fuzz-work/<target>/corpus/ (new inputs stay there, out of the repository),
# runs the target for SECONDS and prints per target the executions, exec/s, coverage and whether
# it found anything. Crash/timeout/OOM inputs land in build-fuzz/fuzz-work/<target>/artifacts/.
# Exits 1 if any target found something. Environment: FUZZ_JOBS (build jobs, default 2),
# FUZZ_FLAGS (more libFuzzer flags; "-fork=1 -ignore_crashes=1" keeps fuzz_dataset going past the
# libhdf5 crashes docs/reliability.md describes and collects every crash input), FUZZ_BUILD_DIR
# (instead of build-fuzz/), FUZZ_NO_BUILD=1 (run what is built).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
[ $# -ge 1 ] && [[ "$1" =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh SECONDS [TARGET...]" >&2; exit 2; }
seconds=$1
shift
all=(fuzz_spec fuzz_dataset fuzz_policy_json fuzz_run_files fuzz_trace_schedule)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
build=${FUZZ_BUILD_DIR:-$src/build-fuzz}
command -v clang++-14 >/dev/null || { echo "fuzz: clang++-14 not found (Debian: clang-14 libclang-rt-14-dev)" >&2; exit 2; }

if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DIL_FUZZ=ON -DIL_WITH_TORCH=OFF -DIL_WITH_PYTHON=OFF >"$build.configure.log" 2>&1 ||
    { cat "$build.configure.log" >&2; exit 2; }
fi
[ -n "${FUZZ_NO_BUILD:-}" ] || cmake --build "$build" -j "${FUZZ_JOBS:-2}" --target "${targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:detect_odr_violation=0}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$src/tests/sanitizers/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$src/tests/sanitizers/ubsan.supp}
export IL_FUZZ_PLUGIN_DIR=$build/plugins

found=0
summary=()
for t in "${targets[@]}"; do
  work=$build/fuzz-work/$t
  mkdir -p "$work/corpus" "$work/artifacts"
  cp -n "$src/tests/fuzz/corpus/$t/"* "$work/corpus/" 2>/dev/null || true
  log=$work/fuzz.log
  echo "== $t: ${seconds}s, log $log"
  set +e
  # shellcheck disable=SC2086
  (cd "$work" && "$build/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" ${FUZZ_FLAGS:-} corpus) >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if [ -z "$execs" ]; then  # -fork=N: the parent's status lines "#N: cov: C ft: F corp: K exec/s: R ..."
    execs=$(sed -n 's/^#\([0-9]*\): cov:.*/\1/p' "$log" | tail -1)
    rate=$(sed -n 's/^#[0-9]*: cov:.* exec\/s:* \([0-9]*\).*/\1/p' "$log" | tail -1)
  fi
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  units=$(ls "$work/corpus" | wc -l)
  crashes=$(ls "$work/artifacts" 2>/dev/null | wc -l)
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    found=1
    result="FOUND (exit $rc, $crashes artifact(s) in $work/artifacts; see $log)"
  else
    result="nothing found"
  fi
  summary+=("$(printf '%-20s execs %-10s exec/s %-6s cov %-6s ft %-6s corpus %-5s %s' "$t" "${execs:-?}" "${rate:-?}" \
    "${cov:-?}" "${ft:-?}" "$units" "$result")")
  echo "${summary[-1]}"
done
echo "== summary (${seconds}s per target)"
printf '%s\n' "${summary[@]}"
exit $found
