#!/usr/bin/python3
"""A rig dataset with its table taken away: every view's depth keeps only its fruit's pixels.

    /usr/bin/python3 scripts/strip_table.py DATASET OUT

Reads DATASET's manifest.csv, depth/<view>.png and labels/<view>.png (0 nothing, 1 table, 2 +
k object k: docs/rig.md), zeroes every depth pixel not on an object, and writes OUT/depth/ with
the intrinsics copied and OUT/manifest.csv pointing at the depth PNGs: the same fruit seen as
if nothing were under them, for `fruitmesh batch --support none` (docs/pipeline.md, "No
table"). Needs Debian's python3-open3d (scripts/install-deps.sh --peers) for PNG input/output.
"""
import csv
import os
import shutil
import sys

import numpy as np
import open3d as o3d


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    root, out = sys.argv[1], sys.argv[2]
    os.makedirs(os.path.join(out, "depth"), exist_ok=True)
    with open(os.path.join(root, "manifest.csv")) as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        stem = os.path.splitext(os.path.basename(row["file"]))[0]
        depth = np.asarray(o3d.io.read_image(os.path.join(root, "depth", stem + ".png"))).copy()
        labels = np.asarray(o3d.io.read_image(os.path.join(root, "labels", stem + ".png")))
        depth[labels < 2] = 0
        o3d.io.write_image(os.path.join(out, "depth", stem + ".png"),
                           o3d.geometry.Image(depth.astype(np.uint16)))
        shutil.copy(os.path.join(root, "depth", stem + ".json"), os.path.join(out, "depth"))
        row["file"] = "depth/" + stem + ".png"
    with open(os.path.join(out, "manifest.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    print(f"{out}: {len(rows)} views without their table")


if __name__ == "__main__":
    main()
