#!/usr/bin/env bash
# Builds every reader's libFuzzer target with clang, ASan and UBSan (build-fuzz/) and runs each
# on its corpus, tests/fuzz/corpus/<target>/ (seeds from scripts/fuzz_seeds.py and every input
# kept by earlier runs).
#   scripts/run-fuzz.sh [--runs N | --seconds S] [--keep] [TARGET...]
#     --runs N      executions per target (default: --seconds 60)
#     --keep        merge the inputs that reached new code back into tests/fuzz/corpus
#     TARGET...     some of the targets (default: every folder of tests/fuzz/corpus)
# Prints one line per target with its executions, seconds and rate; exits non-zero if any
# target crashed, leaving the input as build-fuzz/crash-<target>-* (copy it into the corpus:
# the corpus replay test, tests/fuzz/test_fuzz_corpus.cpp, then fails until it is fixed). The
# targets are tests/fuzz/fuzz_parsers.hpp's kFuzzTargets, one per corpus folder.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-fuzz"
limit=(-max_total_time=60)
keep=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) limit=(-runs="$2"); shift 2 ;;
    --seconds) limit=(-max_total_time="$2"); shift 2 ;;
    --keep) keep=1; shift ;;
    *) targets+=("$1"); shift ;;
  esac
done
if [ ${#targets[@]} -eq 0 ]; then
  for folder in "$root"/tests/fuzz/corpus/*/; do targets+=("$(basename "$folder")"); done
fi
mkdir -p "$build"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFRUITMESH_FUZZ=ON -DFRUITMESH_BUILD_TESTS=OFF > "$build/configure.log"
cmake --build "$build" -j"$(nproc)" --target fuzz_targets > "$build/build.log"

status=0
for target in "${targets[@]}"; do
  seeds="$root/tests/fuzz/corpus/$target"
  if [ ! -x "$build/tests/fuzz/fuzz_$target" ] || [ ! -d "$seeds" ]; then
    echo "run-fuzz.sh: no target '$target' (or no corpus folder $seeds)" >&2
    exit 2
  fi
  work="$build/corpus/$target"
  mkdir -p "$work"
  log="$build/fuzz_$target.log"
  start=$(date +%s)
  # 4 KiB inputs: every reader's header and first records, where the parsing decisions are,
  # at several times the rate of the 64 KiB that whole meshes would need.
  if "$build/tests/fuzz/fuzz_$target" "${limit[@]}" -rss_limit_mb=2048 -max_len=4096 \
       -print_final_stats=1 -artifact_prefix="$build/crash-$target-" \
       "$work" "$seeds" > "$log" 2>&1; then
    result=ok
  else
    result=CRASH
    status=1
  fi
  seconds=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  printf '%-11s %-6s %11s execs in %6ss, %s a second\n' "$target" "$result" "$execs" "$seconds" \
    "$rate"
  if [ "$keep" = 1 ] && [ "$result" = ok ]; then
    "$build/tests/fuzz/fuzz_$target" -merge=1 -max_len=4096 "$seeds" "$work" \
      > "$build/merge_$target.log" 2>&1 || { echo "run-fuzz.sh: merging $target failed" >&2; status=1; }
  fi
done
exit $status
