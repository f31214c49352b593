#!/usr/bin/env python3
"""The fruit shape factor of `heightfield-scaled`: true volume over height-field volume.

    python3 scripts/shape_factor.py RESULTS.csv [RESULTS.csv ...]

Each RESULTS.csv is `fruitmesh batch MANIFEST.csv --method heightfield` output whose manifest
has the true `volume_cm3`. The factor is the one that minimises the squared log error over
every ok view of every file, f = exp(-mean(log(V_heightfield / V_true))), so each view counts
once whatever its size; printed with each file's own value and the spread left after it.
"""
import csv
import math
import statistics
import sys


def log_ratios(path):
    with open(path, newline="") as f:
        return [math.log(float(r["volume_cm3_est"]) / float(r["volume_cm3"]))
                for r in csv.DictReader(f) if r["status"] == "ok" and r.get("volume_cm3")]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    pooled = []
    for path in sys.argv[1:]:
        ratios = log_ratios(path)
        if not ratios:
            sys.exit("%s: no ok rows with a true volume_cm3" % path)
        pooled += ratios
        print("%s: %d views, factor %.4f" % (path, len(ratios), math.exp(-statistics.mean(ratios))))
    factor = math.exp(-statistics.mean(pooled))
    spread = statistics.pstdev(pooled)
    print("all: %d views, factor %.4f; volume error after it: sd %.2f%%"
          % (len(pooled), factor, 100 * spread))


if __name__ == "__main__":
    main()
