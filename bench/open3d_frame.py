#!/usr/bin/python3
"""Whole camera frames: `fruitmesh estimate --all` beside Open3D's plane and clustering.

    /usr/bin/python3 bench/open3d_frame.py FRAME.png[:INTRINSICS.json] [...]
        [--fruitmesh build/apps/fruitmesh/fruitmesh] [--repeat 5] [--warmup 1] [--json]

For every frame (a 16-bit depth PNG and its intrinsics: fruitmesh's JSON, {width, height, fx,
fy, cx, cy, depth_scale}, depth_scale >= 1 units per metre, < 1 metres per unit; without
`:INTRINSICS.json`, the PNG's stem with .json, as `fruitmesh batch` reads it), in one run,
alternating the two (which goes first swaps every repeat) so machine noise hits both alike:

* fruitmesh: the whole process `fruitmesh estimate FRAME.png --intrinsics INTRINSICS.json --all
  --json`, wall time around the subprocess (start-up, reading the PNG, the plane, clustering
  and the volume of every object), its own `timings_ms` (load, segment, total) and the number
  of objects (`fruits`) it found;
* Open3D 0.16, in a worker /usr/bin/python3 process started once with OMP_NUM_THREADS=1 (one
  core, as fruitmesh has; Python start-up and the import excluded, timed inside the worker):
  read_image, PointCloud.create_from_depth_image (PinholeCameraIntrinsic, depth_scale),
  segment_plane (5 mm, 3 points, 1000 iterations), the points more than 5 mm above the plane on
  the camera side, voxel_down_sample (0.7 mm, fruitmesh's thinning cell),
  remove_statistical_outlier (20 neighbours, 3 sigma), cluster_dbscan (eps 5 mm, 10 points),
  then the clusters of at least 50 points counted (fruitmesh's object rule).

Open3D does the segmentation only; fruitmesh's times include its volumes too (its `segment`
stage is the like-for-like part). Prints per frame the min and median of each (`--repeat`
timed runs after `--warmup` untimed ones), the ratio Open3D / fruitmesh of the medians and the
objects each found; `--json` prints the same as one JSON object instead.
"""
import argparse
import json
import os
import statistics
import struct
import subprocess
import sys
import time

PLANE_THRESHOLD_M, RANSAC_N, RANSAC_ITERATIONS = 0.005, 3, 1000
ABOVE_PLANE_M = 0.005
VOXEL_M = 0.0007                 # fruitmesh thins to 0.7 mm cells before segmenting
SOR_NEIGHBOURS, SOR_STD_RATIO = 20, 3.0
DBSCAN_EPS_M, DBSCAN_MIN_POINTS = 0.005, 10
MIN_OBJECT_POINTS = 50           # fruitmesh's objects are clusters of at least 50 points


def png_size(path):
    """Width and height from the PNG's IHDR, for intrinsics files without them."""
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise SystemExit("%s: not a PNG" % path)
    return struct.unpack(">II", head[16:24])


def read_intrinsics(png, path):
    with open(path) as f:
        k = json.load(f)
    try:
        fx, fy, cx, cy, scale = (float(k[name]) for name in ("fx", "fy", "cx", "cy", "depth_scale"))
    except KeyError as e:
        raise SystemExit("%s: not fruitmesh's intrinsics format (no %s)" % (path, e))
    coeffs = k.get("coeffs") or []
    if isinstance(k.get("distortion"), list):
        coeffs = k["distortion"]
    if any(float(c) != 0 for c in coeffs):
        print("warning: %s has distortion; Open3D's PinholeCameraIntrinsic ignores it" % path,
              file=sys.stderr)
    width, height = png_size(png)
    if ("width" in k and int(k["width"]) != width) or ("height" in k and int(k["height"]) != height):
        raise SystemExit("%s: %dx%d, but %s says %sx%s" % (png, width, height, path, k.get("width"),
                                                          k.get("height")))
    # Open3D's depth_scale is units per metre; fruitmesh takes metres per unit below 1.
    units_per_metre = scale if scale >= 1 else 1.0 / scale
    return {"png": png, "width": width, "height": height, "fx": fx, "fy": fy, "cx": cx, "cy": cy,
            "depth_scale": units_per_metre}


# ---------------------------------------------------------------- the Open3D worker


def worker():
    """Reads one frame request (JSON) a line from stdin, answers one JSON line on stdout."""
    import numpy as np
    import open3d as o3d
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    out = sys.stdout
    sys.stdout = sys.stderr   # nothing but answers on the pipe
    out.write(json.dumps({"ready": True, "open3d": o3d.__version__,
                          "omp_num_threads": os.environ.get("OMP_NUM_THREADS")}) + "\n")
    out.flush()
    for line in sys.stdin:
        k = json.loads(line)
        stages = {}
        start = last = time.perf_counter()

        def lap(name):
            nonlocal last
            now = time.perf_counter()
            stages[name] = 1e3 * (now - last)
            last = now

        depth = o3d.io.read_image(k["png"])
        lap("read")
        intrinsic = o3d.camera.PinholeCameraIntrinsic(k["width"], k["height"], k["fx"], k["fy"],
                                                      k["cx"], k["cy"])
        cloud = o3d.geometry.PointCloud.create_from_depth_image(
            depth, intrinsic, depth_scale=k["depth_scale"], depth_trunc=1e6)
        lap("cloud")
        plane, inliers = cloud.segment_plane(distance_threshold=PLANE_THRESHOLD_M,
                                             ransac_n=RANSAC_N, num_iterations=RANSAC_ITERATIONS)
        lap("plane")
        normal, d = np.asarray(plane[:3]), plane[3]
        scale = np.linalg.norm(normal)
        normal, d = normal / scale, d / scale
        if d < 0:  # orient toward the camera at the origin
            normal, d = -normal, -d
        points = np.asarray(cloud.points)
        above = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(
            points[(points @ normal + d) > ABOVE_PLANE_M]))
        lap("above")
        thinned = above.voxel_down_sample(VOXEL_M)
        lap("voxel")
        kept, _ = thinned.remove_statistical_outlier(nb_neighbors=SOR_NEIGHBOURS,
                                                     std_ratio=SOR_STD_RATIO)
        lap("sor")
        labels = np.asarray(kept.cluster_dbscan(eps=DBSCAN_EPS_M, min_points=DBSCAN_MIN_POINTS))
        lap("dbscan")
        sizes = np.bincount(labels[labels >= 0]) if len(labels) else np.zeros(0, dtype=int)
        objects = sorted((int(s) for s in sizes if s >= MIN_OBJECT_POINTS), reverse=True)
        lap("count")
        total = 1e3 * (time.perf_counter() - start)
        out.write(json.dumps({
            "ms": total, "stages_ms": stages, "objects": len(objects), "object_points": objects,
            "points": {"input": len(cloud.points), "plane": len(inliers), "above": len(above.points),
                       "thinned": len(thinned.points), "kept": len(kept.points)},
            "plane": [float(x) for x in normal] + [float(d)]}) + "\n")
        out.flush()


class Open3DWorker:
    def __init__(self):
        env = dict(os.environ)
        env.setdefault("OMP_NUM_THREADS", "1")  # one core, as fruitmesh's estimate has
        self.process = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker"],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env,
                                        text=True, bufsize=1)
        self.info = self._answer()

    def _answer(self):
        line = self.process.stdout.readline()
        if not line:
            raise SystemExit("the Open3D worker died (exit %s)" % self.process.wait())
        return json.loads(line)

    def run(self, frame):
        self.process.stdin.write(json.dumps(frame) + "\n")
        self.process.stdin.flush()
        return self._answer()

    def close(self):
        self.process.stdin.close()
        self.process.wait()


# ---------------------------------------------------------------- fruitmesh


def run_fruitmesh(binary, png, intrinsics):
    command = [binary, "estimate", png, "--intrinsics", intrinsics, "--all", "--json"]
    start = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = 1e3 * (time.perf_counter() - start)
    if done.returncode != 0:
        raise SystemExit("%s: exit %d: %s" % (" ".join(command), done.returncode, done.stderr.strip()))
    result = json.loads(done.stdout)
    return {"ms": wall, "timings_ms": result.get("timings_ms", {}),
            "objects": len(result["fruits"]),
            "volumes_cm3": [f.get("volume_cm3") for f in result["fruits"]]}


def summary(values):
    return {"min": min(values), "median": statistics.median(values)}


def measure(frame, binary, o3d_worker, repeat, warmup):
    fm_runs, o3d_runs = [], []
    for i in range(warmup + repeat):
        order = ("fruitmesh", "open3d") if i % 2 == 0 else ("open3d", "fruitmesh")
        for who in order:
            if who == "fruitmesh":
                r = run_fruitmesh(binary, frame["png"], frame["intrinsics"])
                if i >= warmup:
                    fm_runs.append(r)
            else:
                r = o3d_worker.run(frame["open3d"])
                if i >= warmup:
                    o3d_runs.append(r)
    stage_names = sorted({s for r in fm_runs for s in r["timings_ms"]})
    o3d_stages = list(o3d_runs[0]["stages_ms"])
    return {
        "frame": frame["png"], "intrinsics": frame["intrinsics"],
        "points": o3d_runs[0]["points"]["input"],
        "fruitmesh": {
            "process_ms": summary([r["ms"] for r in fm_runs]),
            "timings_ms": {s: summary([r["timings_ms"][s] for r in fm_runs if s in r["timings_ms"]])
                           for s in stage_names},
            "objects": sorted({r["objects"] for r in fm_runs}),
            "volumes_cm3": fm_runs[-1]["volumes_cm3"],
        },
        "open3d": {
            "ms": summary([r["ms"] for r in o3d_runs]),
            "stages_ms": {s: summary([r["stages_ms"][s] for r in o3d_runs]) for s in o3d_stages},
            "objects": sorted({r["objects"] for r in o3d_runs}),
            "object_points": o3d_runs[-1]["object_points"],
            "points": o3d_runs[-1]["points"],
        },
    }


def counts(values):
    return "/".join(str(v) for v in values)  # more than one when runs disagree


def print_table(results, info, repeat, warmup):
    print("%d timed runs per frame after %d warm-up, alternating; Open3D %s on OMP_NUM_THREADS=%s, "
          "in-process; fruitmesh the whole process" % (repeat, warmup, info["open3d"],
                                                       info["omp_num_threads"]))
    print("| frame | points | fruitmesh process min / median ms | fruitmesh internal total (segment) "
          "median ms | Open3D min / median ms | Open3D / fruitmesh | objects fruitmesh / Open3D |")
    print("|---|---|---|---|---|---|---|")
    for r in results:
        fm, o3 = r["fruitmesh"], r["open3d"]
        total = fm["timings_ms"].get("total", {}).get("median", float("nan"))
        segment = fm["timings_ms"].get("segment", {}).get("median", float("nan"))
        print("| %s | %d | %.1f / %.1f | %.1f (%.1f) | %.1f / %.1f | %.2fx | %s / %s |"
              % (os.path.basename(r["frame"]), r["points"], fm["process_ms"]["min"],
                 fm["process_ms"]["median"], total, segment, o3["ms"]["min"], o3["ms"]["median"],
                 o3["ms"]["median"] / fm["process_ms"]["median"], counts(fm["objects"]),
                 counts(o3["objects"])))
    for r in results:
        fm, o3 = r["fruitmesh"], r["open3d"]
        print("%s: fruitmesh timings_ms median: %s" % (os.path.basename(r["frame"]), ", ".join(
            "%s %.1f" % (s, v["median"]) for s, v in fm["timings_ms"].items())))
        print("%s: Open3D stages median ms: %s" % (os.path.basename(r["frame"]), ", ".join(
            "%s %.1f" % (s, v["median"]) for s, v in o3["stages_ms"].items())))
        p = o3["points"]
        print("%s: Open3D points: %d in, %d plane, %d above, %d thinned, %d after SOR; objects' "
              "points %s" % (os.path.basename(r["frame"]), p["input"], p["plane"], p["above"],
                             p["thinned"], p["kept"], o3["object_points"]))


def main():
    if sys.argv[1:] == ["--worker"]:
        return worker()
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("frames", nargs="+", metavar="FRAME.png[:INTRINSICS.json]")
    parser.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs of each, per frame")
    parser.add_argument("--warmup", type=int, default=1, help="untimed runs of each first")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")
    args = parser.parse_args()
    if args.repeat < 1 or args.warmup < 0:
        parser.error("--repeat must be at least 1, --warmup at least 0")
    if not os.access(args.fruitmesh, os.X_OK):
        parser.error("no fruitmesh binary at %s (--fruitmesh)" % args.fruitmesh)

    frames = []
    for spec in args.frames:
        png, _, intrinsics = spec.partition(":")
        intrinsics = intrinsics or os.path.splitext(png)[0] + ".json"
        frames.append({"png": png, "intrinsics": intrinsics,
                       "open3d": read_intrinsics(os.path.abspath(png), intrinsics)})

    o3d_worker = Open3DWorker()
    try:
        results = [measure(f, args.fruitmesh, o3d_worker, args.repeat, args.warmup) for f in frames]
    finally:
        o3d_worker.close()

    if args.json:
        json.dump({"repeat": args.repeat, "warmup": args.warmup, "open3d": o3d_worker.info["open3d"],
                   "omp_num_threads": o3d_worker.info["omp_num_threads"], "frames": results},
                  sys.stdout, indent=1)
        print()
    else:
        print_table(results, o3d_worker.info, args.repeat, args.warmup)


if __name__ == "__main__":
    main()
