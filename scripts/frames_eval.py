#!/usr/bin/env python3
"""Every fruit of rig frames (`fruitmesh scan --frames K`), measured with `estimate --all`.

    scripts/frames_eval.py DATASET [--fruitmesh BIN] [--json OUT.json]

For each frame of DATASET's manifest, runs `fruitmesh estimate depth/<view>.png --intrinsics
depth/<view>.json --all --json` and matches the objects it reports to poses.json's truth: each
reported object goes to the truth object whose box centre (camera frame) lies nearest its
centroid, when that is within the truth's own half-diagonal plus 10 mm. Prints, over all frames:
fruit found (exactly one object matched, and that object matched to nothing else), fruit merged
(an object matched to a fruit whose truth neighbour within 5 mm... see below), distractors found,
objects matched to nothing, and each found fruit's volume error against its mesh's volume (mean
and sd). A truth fruit is "merged" when the object matched to it spans another truth object's
centre too (its pixel box holds that object's projected centre).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_BIN = os.path.join(HERE, "..", "build", "apps", "fruitmesh", "fruitmesh")
MATCH_SLACK_M = 0.010  # an object's visible centroid lies inside its truth box, give or take


def run(args):
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(" ".join(args) + ": " + out.stderr.strip())
    return out.stdout


def mesh_facts(binary, path, cache):
    """(volume cm^3, vertices) of a closed mesh file, by fruitmesh audit and convert."""
    if path not in cache:
        volume = json.loads(run([binary, "audit", "--json", path]))["volume_cm3"]["exact"]
        with tempfile.TemporaryDirectory() as tmp:
            xyz = os.path.join(tmp, "v.xyz")
            run([binary, "convert", path, "--as", "cloud", "--encoding", "ascii", "--out", xyz])
            with open(xyz) as f:
                vertices = [tuple(map(float, line.split()[:3])) for line in f if line.strip()]
        cache[path] = (volume, vertices)
    return cache[path]


def transform(T, p):
    return tuple(sum(T[r][c] * (p[c] if c < 3 else 1.0) for c in range(4)) for r in range(3))


def project(intrinsics, p):
    return (intrinsics["fx"] * p[0] / p[2] + intrinsics["cx"],
            intrinsics["fy"] * p[1] / p[2] + intrinsics["cy"])


def truth_objects(binary, root, entry, cache):
    """The objects of one view's poses.json entry: mesh, volume, camera-frame box centre and
    half-diagonal, whether it is a fruit (distractor meshes say so in their name)."""
    truths = []
    for obj in entry["objects"]:
        volume, vertices = mesh_facts(binary, os.path.join(root, obj["mesh"]), cache)
        points = [transform(obj["T_camera_model"], v) for v in vertices]
        lo = [min(p[k] for p in points) for k in range(3)]
        hi = [max(p[k] for p in points) for k in range(3)]
        centre = tuple((a + b) / 2 for a, b in zip(lo, hi))
        half = sum((b - a) ** 2 for a, b in zip(lo, hi)) ** 0.5 / 2
        truths.append({"mesh": obj["mesh"], "volume": volume, "centre": centre, "half": half,
                       "fruit": "distractor" not in obj["mesh"], "matched": []})
    return truths


def matching_truth(centroid, truths):
    """The truth object whose box centre lies nearest a reported centroid, when within its
    half-diagonal plus MATCH_SLACK_M; else None."""
    best = min(truths, key=lambda t: sum((a - b) ** 2 for a, b in zip(centroid, t["centre"])))
    d = sum((a - b) ** 2 for a, b in zip(centroid, best["centre"])) ** 0.5
    return best if d <= best["half"] + MATCH_SLACK_M else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("--fruitmesh", default=DEFAULT_BIN)
    parser.add_argument("--json", help="write per-object rows here")
    args = parser.parse_args()
    root = args.dataset
    with open(os.path.join(root, "poses.json")) as f:
        poses = json.load(f)
    cache, rows = {}, []
    counts = {"frames": 0, "fruit": 0, "found": 0, "merged": 0, "missed": 0,
              "distractors": 0, "distractors_found": 0, "unmatched_objects": 0}
    errors = []
    for view, entry in sorted(poses.items()):
        stem = os.path.splitext(os.path.basename(view))[0]
        png = os.path.join(root, "depth", stem + ".png")
        intrinsics_path = os.path.join(root, "depth", stem + ".json")
        with open(intrinsics_path) as f:
            intrinsics = json.load(f)
        report = json.loads(run([args.fruitmesh, "estimate", png, "--intrinsics", intrinsics_path,
                                 "--all", "--json"]))
        counts["frames"] += 1
        truths = truth_objects(args.fruitmesh, root, entry, cache)
        for found in report["fruits"]:
            best = matching_truth(found["centroid_m"], truths)
            if best is not None:
                best["matched"].append(found)
            else:
                counts["unmatched_objects"] += 1
        for t in truths:
            key = "fruit" if t["fruit"] else "distractors"
            counts[key] += 1
            if len(t["matched"]) != 1:
                if t["fruit"]:
                    counts["missed"] += 1
                continue
            found = t["matched"][0]
            u0, v0, u1, v1 = found["bbox_px"]
            spans_other = any(
                o is not t and u0 <= project(intrinsics, o["centre"])[0] < u1
                and v0 <= project(intrinsics, o["centre"])[1] < v1 for o in truths)
            if not t["fruit"]:
                counts["distractors_found"] += 1
                continue
            if spans_other:
                counts["merged"] += 1
                continue
            counts["found"] += 1
            if found.get("volume_cm3") is not None:
                error = found["volume_cm3"] / t["volume"] - 1
                errors.append(error)
                rows.append({"view": view, "mesh": t["mesh"], "true_cm3": t["volume"],
                             "volume_cm3": found["volume_cm3"], "error": error})
    print(json.dumps(counts))
    if errors:
        print("found fruit volume error: mean %+.2f%%, sd %.2f%% over %d fruit" % (
            100 * statistics.mean(errors), 100 * statistics.pstdev(errors), len(errors)))
    print("fruit found %.1f%% (%d of %d), merged %d" % (
        100 * counts["found"] / max(1, counts["fruit"]), counts["found"], counts["fruit"],
        counts["merged"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"counts": counts, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
