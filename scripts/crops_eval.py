#!/usr/bin/env python3
"""Crops of a frame's cloud around each object: do they agree with the whole frame?

    scripts/crops_eval.py DATASET [--frames N] [--fruitmesh BIN] [--json OUT.json]

For each of the first N frames of DATASET (a `fruitmesh scan --frames K` folder), runs
`fruitmesh estimate depth/<view>.png --intrinsics depth/<view>.json --all --json`, then, for
every object it measured whose pixel box is at least MIN_BOX_PX wide and tall, cuts five crops
out of the frame's cloud (`fruitmesh convert` of the depth PNG): boxes CROP_SCALE times the
object's own, centred on it and shifted by SHIFT of the crop's size toward each corner, so each
holds the whole object and parts of its neighbours and table, as a user framing a fruit by hand
would. Each crop goes through `fruitmesh estimate CROP.xyz --json` (no region: the fruit is the
object the crop was pointed at) and its volume is compared with the object's volume in the
whole frame. Prints how many objects have every crop within TOLERANCE (5%), for the fruit and
the distractors apart (each object matched to poses.json's truth as frames_eval.py matches it),
and the spread of the crops' relative differences.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

from frames_eval import matching_truth, truth_objects

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_BIN = os.path.join(HERE, "..", "build", "apps", "fruitmesh", "fruitmesh")
MIN_BOX_PX = 20      # smaller objects are slivers at the frame's border or far distractors
CROP_SCALE = 2.5     # the crop's side against the object's box: neighbours come in at the edges
SHIFT = 0.15         # of the crop's size, toward each corner: the fruit off the crop's centre
TOLERANCE = 0.05     # issue acceptance: crops agree within 5%


def run(args):
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(" ".join(args) + ": " + out.stderr.strip())
    return out.stdout


def read_xyz(path):
    points = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 3:
                points.append((float(parts[0]), float(parts[1]), float(parts[2])))
    return points


def crops_of(box, width, height):
    """The five crop boxes [u0, v0, u1, v1) of an object's box, clipped to the image."""
    u0, v0, u1, v1 = box
    cu, cv = (u0 + u1) / 2, (v0 + v1) / 2
    w, h = CROP_SCALE * (u1 - u0), CROP_SCALE * (v1 - v0)
    out = []
    for du, dv in ((0, 0), (-1, -1), (1, -1), (-1, 1), (1, 1)):
        a = cu + du * SHIFT * w - w / 2
        b = cv + dv * SHIFT * h - h / 2
        out.append((max(0, a), max(0, b), min(width, a + w), min(height, b + h)))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--fruitmesh", default=DEFAULT_BIN)
    parser.add_argument("--json")
    args = parser.parse_args()

    with open(os.path.join(args.dataset, "manifest.csv")) as f:
        views = [line.split(",")[0] for line in f.read().splitlines()[1:] if line]
    views = views[: args.frames]
    stems = [os.path.splitext(os.path.basename(v))[0] for v in views]
    with open(os.path.join(args.dataset, "poses.json")) as f:
        poses = json.load(f)
    per_object, meshes = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        for view, stem in zip(views, stems):
            png = os.path.join(args.dataset, "depth", stem + ".png")
            intr = os.path.join(args.dataset, "depth", stem + ".json")
            frame = json.loads(run([args.fruitmesh, "estimate", png, "--intrinsics", intr,
                                    "--all", "--json"]))
            with open(intr) as f:
                k = json.load(f)
            xyz = os.path.join(tmp, "frame.xyz")
            run([args.fruitmesh, "convert", png, "--intrinsics", intr, "--out", xyz,
                 "--encoding", "ascii"])
            points = read_xyz(xyz)
            pixels = [(k["fx"] * x / z + k["cx"], k["fy"] * y / z + k["cy"]) for x, y, z in points]
            truths = truth_objects(args.fruitmesh, args.dataset, poses[view], meshes)
            for fruit in frame["fruits"]:
                box = fruit.get("bbox_px")
                if fruit.get("volume_cm3") is None or box is None:
                    continue
                if box[2] - box[0] < MIN_BOX_PX or box[3] - box[1] < MIN_BOX_PX:
                    continue
                whole = fruit["volume_cm3"]
                differences = []
                for c, (a, b, e, d) in enumerate(crops_of(box, k["width"], k["height"])):
                    crop = os.path.join(tmp, "crop.xyz")
                    with open(crop, "w") as f:
                        for (x, y, z), (u, v) in zip(points, pixels):
                            if a <= u < e and b <= v < d:
                                f.write(f"{x:.6f} {y:.6f} {z:.6f}\n")
                    try:
                        volume = json.loads(run([args.fruitmesh, "estimate", crop, "--json"]))[
                            "volume_cm3"]
                        differences.append(volume / whole - 1)
                    except RuntimeError as error:
                        differences.append(float("nan"))
                        print(f"{stem} object {fruit['id']} crop {c}: {error}", file=sys.stderr)
                truth = matching_truth(fruit["centroid_m"], truths)
                kind = "unmatched" if truth is None else "fruit" if truth["fruit"] else "distractor"
                per_object.append({"frame": stem, "id": fruit["id"], "kind": kind,
                                   "volume_cm3": whole, "differences": differences})
                print(f"{stem} object {fruit['id']} ({kind}, {whole:.1f} cm^3): " +
                      " ".join(f"{100 * x:+.1f}%" for x in differences), file=sys.stderr)

    def agrees(o):
        return all(abs(x) <= TOLERANCE for x in o["differences"])  # NaN: a refused crop

    every = [x for o in per_object for x in o["differences"] if x == x]
    summary = {
        "frames": len(stems),
        "objects": len(per_object),
        "agree_within_5pct": sum(agrees(o) for o in per_object),
    }
    for kind in ("fruit", "distractor", "unmatched"):
        summary[kind] = sum(o["kind"] == kind for o in per_object)
        summary[kind + "_agree_within_5pct"] = sum(agrees(o) for o in per_object if o["kind"] == kind)
    summary.update({
        "crops": sum(len(o["differences"]) for o in per_object),
        "crops_refused": sum(x != x for o in per_object for x in o["differences"]),
        "median_abs_difference": statistics.median(abs(x) for x in every) if every else None,
        "max_abs_difference": max(abs(x) for x in every) if every else None,
    })
    print(json.dumps(summary))
    print(f"objects whose five crops agree within 5%: {summary['agree_within_5pct']} of "
          f"{summary['objects']} (fruit {summary['fruit_agree_within_5pct']} of "
          f"{summary['fruit']}, distractors {summary['distractor_agree_within_5pct']} of "
          f"{summary['distractor']}, unmatched {summary['unmatched']}); crops' |difference| median "
          f"{100 * (summary['median_abs_difference'] or 0):.2f}%, max "
          f"{100 * (summary['max_abs_difference'] or 0):.2f}%, {summary['crops_refused']} refused")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "objects": per_object}, f, indent=1)


if __name__ == "__main__":
    main()
