#!/usr/bin/env bash
# Runs hinfgen's fuzz targets with cargo-fuzz (libFuzzer) on stable Rust, each for a
# given number of executions with a 1 s per-input timeout, and prints the totals.
#
#   fuzz/run.sh [RUNS] [TARGET...]      e.g.  fuzz/run.sh 1000000 urdf spec expr
#
# RUNS defaults to 1000000 per target; TARGET to all three (urdf, spec, expr). The corpus
# of each target (fuzz/corpus/TARGET, not committed) is seeded from tests/fixtures/ and
# robots/, and from fuzz/seeds/TARGET/ (expressions; inputs of earlier findings), and
# grows from run to run. A crash, a stack overflow or an input over 1 s (wall clock)
# stops that target and leaves the input in fuzz/artifacts/TARGET/; the log is
# fuzz/logs/TARGET.log. Exits non-zero if any target found something. Do not edit this
# script while it runs (bash reads it as it goes).
#
# Environment: FUZZ_TARGET_DIR (build directory, default /work/target-fuzz or
# fuzz/target), FUZZ_NICE (niceness, default 10), FUZZ_MAX_LEN (libFuzzer -max_len,
# default 65536), FUZZ_ARGS (more libFuzzer flags). Each target gets its dictionary of
# tags, keys and tokens, fuzz/dict/TARGET.dict.
set -uo pipefail
cd "$(dirname "$0")/.."
root=$PWD

runs=${1:-1000000}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(urdf spec expr)

if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "cargo-fuzz is not installed: cargo install cargo-fuzz --locked" >&2
  exit 2
fi
if [ -n "${FUZZ_TARGET_DIR:-}" ]; then
  target_dir=$FUZZ_TARGET_DIR
elif [ -d /work ] && [ -w /work ]; then
  target_dir=/work/target-fuzz
else
  target_dir=$root/fuzz/target
fi
nice_level=${FUZZ_NICE:-10}
max_len=${FUZZ_MAX_LEN:-65536}

seed() {
  local t=$1 dir=$root/fuzz/corpus/$1
  mkdir -p "$dir"
  case $t in
    urdf) cp -n tests/fixtures/urdf/*.urdf tests/fixtures/bad_urdf/*.urdf robots/*.urdf "$dir"/ ;;
    spec) cp -n tests/fixtures/*/*.toml robots/*.toml "$dir"/ ;;
    expr) cp -n fuzz/seeds/expr/* "$dir"/ ;;
  esac
  # regression inputs of earlier findings (see README.md)
  if [ -d "fuzz/seeds/$t" ] && [ "$t" != expr ]; then
    cp -n "fuzz/seeds/$t"/* "$dir"/
  fi
}

mkdir -p fuzz/logs
echo "== building ${targets[*]} (cargo fuzz build --sanitizer none --debug-assertions)"
for t in "${targets[@]}"; do
  nice -n "$nice_level" cargo fuzz build --sanitizer none --debug-assertions \
    --target-dir "$target_dir" "$t" >"fuzz/logs/build-$t.log" 2>&1 \
    || { echo "build of $t failed: fuzz/logs/build-$t.log" >&2; exit 2; }
done
status=0
summary=()
for t in "${targets[@]}"; do
  seed "$t"
  mkdir -p "fuzz/artifacts/$t"
  log=fuzz/logs/$t.log
  echo "== $t: $runs runs (corpus fuzz/corpus/$t, log $log)"
  t0=$(date +%s.%N)
  nice -n "$nice_level" cargo fuzz run --sanitizer none --debug-assertions \
    --target-dir "$target_dir" "$t" "fuzz/corpus/$t" -- \
    -runs="$runs" -timeout=1 -rss_limit_mb=4096 -max_len="$max_len" \
    -print_final_stats=1 -dict="fuzz/dict/$t.dict" ${FUZZ_ARGS:-} >"$log" 2>&1
  rc=$?
  t1=$(date +%s.%N)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # libFuzzer's own average is in whole seconds (0 under one second): wall time instead
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
  rate=$(awk -v n="${execs:-0}" -v s="$secs" 'BEGIN { printf "%.0f", (s > 0 ? n / s : 0) }')
  added=$(sed -n 's/^stat::new_units_added: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
  found=$(grep -o 'Test unit written to .*' "$log" | sed 's/Test unit written to //' | tr '\n' ' ')
  if [ $rc -ne 0 ] || [ -n "$found" ]; then
    status=1
    echo "   FOUND (exit $rc): ${found:-see $log}"
    grep -m3 -E "panicked at|overflowed its stack|ERROR: libFuzzer|ALARM|deadly signal" "$log" | sed 's/^/   /'
  fi
  summary+=("$(printf '%-5s %12s execs %8s exec/s %6s s  %-22s new units %s  %s' \
    "$t" "${execs:-?}" "${rate:-?}" "${secs:-?}" "${cov:-cov: ?}" "${added:-?}" \
    "$([ $rc -eq 0 ] && echo ok || echo "FOUND: ${found:-exit $rc}")")")
done

echo
echo "target     executions     speed     time  coverage (libFuzzer)   corpus growth   result"
for line in "${summary[@]}"; do echo "$line"; done
exit $status
