#!/usr/bin/env python3
"""Renders one view's fruit as each reconstruction strategy closes it, tiled into one PNG.

    python3 scripts/render_strategies.py VIEW OUT.png [--fruitmesh BIN] [--height M]
        [--crop PX]

Each strategy's mesh comes from `fruitmesh reconstruct VIEW --method M [--complete C]`; all of
them are then rendered by the virtual rig (`fruitmesh scan MESH... --noise none --rolls 0`),
each lying on the table with the camera HEIGHT metres above it, and the centre CROP x CROP
pixels of every RGB image are tiled left to right, top to bottom, four to a row, in the order
of STRATEGIES below. Python 3 standard library only.
"""

import argparse
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import register_draw as draw  # noqa: E402
import register_eval as ev  # noqa: E402

# (name, --method, --complete), in tile order.
STRATEGIES = [("hull", "hull", "none"), ("mirror-hull", "hull", "mirror"),
              ("mirror-alpha", "alpha", "mirror"), ("mirror-wrap", "wrap", "mirror"),
              ("mirror-poisson", "poisson", "mirror"), ("mirror-afront", "afront", "mirror"),
              ("heightfield", "heightfield", "none")]
COLUMNS = 4


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("view")
    ap.add_argument("out")
    ap.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    ap.add_argument("--height", type=float, default=0.14)
    ap.add_argument("--crop", type=int, default=190)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        meshes = []
        for name, method, complete in STRATEGIES:
            mesh = os.path.join(tmp, "%02d_%s.ply" % (len(meshes), name))
            command = [args.fruitmesh, "reconstruct", args.view, "--method", method, "--out", mesh]
            if method != "heightfield":
                command += ["--complete", complete]
            subprocess.run(command, check=True, capture_output=True)
            meshes.append(mesh)
        scan = os.path.join(tmp, "scan")
        subprocess.run([args.fruitmesh, "scan", *meshes, "--heights", str(args.height),
                        "--rolls", "0", "--noise", "none", "--out", scan],
                       check=True, capture_output=True)
        rgb = sorted(os.listdir(os.path.join(scan, "rgb")))
        crop = args.crop
        rows = (len(rgb) + COLUMNS - 1) // COLUMNS
        width, height = COLUMNS * crop, rows * crop
        canvas = bytearray(b"\xff" * (3 * width * height))
        for k, name in enumerate(rgb):
            w, h, pixels = ev.read_png8(os.path.join(scan, "rgb", name), 3)
            x0, y0 = (w - crop) // 2, (h - crop) // 2
            tx, ty = (k % COLUMNS) * crop, (k // COLUMNS) * crop
            for y in range(crop):
                src = 3 * ((y0 + y) * w + x0)
                dst = 3 * ((ty + y) * width + tx)
                canvas[dst:dst + 3 * crop] = pixels[src:src + 3 * crop]
        draw.write_png_rgb8(args.out, width, height, canvas)
    print("%s: %s" % (args.out, ", ".join(name for name, _, _ in STRATEGIES)))


if __name__ == "__main__":
    main()
