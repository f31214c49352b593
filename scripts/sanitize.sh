#!/usr/bin/env bash
# Builds the library, the command line and the tests with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (build-sanitize/, optimised, with frame pointers) and runs the
# tests; any finding stops the process that met it, so its test fails. Third-party findings
# suppressed by name are in tests/sanitize/ubsan.supp, each with its reason.
#   scripts/sanitize.sh
# Two tests are left out, as they cannot run under ASan: package_downstream (it builds an
# example against the installed, instrumented libraries without the sanitizers' runtime) and
# CliFaults.TenMillionPointsRunUnderAGibibyte (ASan's shadow memory alone exceeds the 1 GiB
# address-space cap that test sets).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-sanitize"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DFRUITMESH_SANITIZE=ON -DFRUITMESH_PYTHON=OFF > /dev/null
cmake --build "$build" -j"$(nproc)"
ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions="$root/tests/sanitize/ubsan.supp" \
  ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 900 \
  -E '^(package_downstream|CliFaults.TenMillionPointsRunUnderAGibibyte)$'
