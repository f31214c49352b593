#!/usr/bin/env bash
# Builds and tests fruitmesh as it builds on a CGAL release other than the 5.5 series it was
# written against: CGAL through its public API only (-DFRUITMESH_CGAL_PUBLIC_ONLY=ON, what
# src/convex_hull.cpp compiles on any other release), in build-cgal-public/. A newer CGAL,
# unpacked (header-only), is used when CGAL_DIR names its lib/cmake/CGAL folder.
#   scripts/cgal_public_api.sh            every test, then the hull's time both ways
#   CGAL_DIR=/opt/CGAL-6.0.1/lib/cmake/CGAL scripts/cgal_public_api.sh
# Exits non-zero when a test fails. The timing is bench_pipeline's BM_ConvexHull (Google
# Benchmark, median of 5) in that tree and in build-cgal-internal/ (the default path, on the
# system's CGAL whatever CGAL_DIR says), run one after the other. package_downstream is left
# out: it tests the installed package, not the hull, and is the same on either path.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
public="$root/build-cgal-public"
internal="$root/build-cgal-internal"
options=(-DFRUITMESH_CGAL_PUBLIC_ONLY=ON -DFRUITMESH_BUILD_BENCH=ON -DFRUITMESH_PYTHON=OFF)
if [ -n "${CGAL_DIR:-}" ]; then options+=(-DCGAL_DIR="$CGAL_DIR"); fi
cmake -S "$root" -B "$public" "${options[@]}" | grep 'fruitmesh: CGAL'
cmake --build "$public" -j"$(nproc)"
ctest --test-dir "$public" --output-on-failure -j"$(nproc)" -E '^package_downstream$'

env -u CGAL_DIR cmake -S "$root" -B "$internal" -DFRUITMESH_BUILD_TESTS=OFF \
  -DFRUITMESH_BUILD_BENCH=ON -DFRUITMESH_PYTHON=OFF | grep 'fruitmesh: CGAL'
cmake --build "$internal" -j"$(nproc)" --target bench_pipeline
for tree in "$internal" "$public"; do
  echo "$tree:"
  "$tree/bench/bench_pipeline" --benchmark_filter='BM_ConvexHull$' --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true 2>/dev/null | grep -E 'median'
done
