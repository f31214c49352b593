#!/usr/bin/python3
"""Surface strategies per sample: fruitmesh's beside Open3D's, on the same clouds.

    /usr/bin/python3 bench/open3d_strategies.py MANIFEST.csv
        [--fruitmesh build/apps/fruitmesh/fruitmesh] [--every 7] [--json OUT.json]

Every `--every`-th cloud of the manifest (default 7: 60 of the 420 synthetic views, every
fruit and height) is run through

* fruitmesh: `fruitmesh estimate CLOUD --method M --json` for every method; the time is the
  strategy's own stage (`timings_ms`: hull, alpha, wrap, poisson, afront or heightfield),
  after the same segmentation and, for mirror-*, the same mirror completion;
* Open3D 0.16 (one OpenMP thread, as fruitmesh runs on one): the fruit segmented and
  mirror-completed by bench/open3d_chain.py's chain (plane, SOR, DBSCAN, fruit frame, mirror),
  then create_from_point_cloud_alpha_shape, create_from_point_cloud_poisson and
  create_from_point_cloud_ball_pivoting on the completed points, with parameters from the
  measured point spacing as fruitmesh's rules (alpha 4 spacings; ball radii 1, 2, 4 spacings;
  Poisson depth 8); normals by Open3D's PCA (30 neighbours), turned away from the centroid.

It prints, per strategy, the median time of the surface step, the share of watertight meshes
and the bias and spread of the relative volume error (watertight ones; truth from the
manifest's volume_cm3). Open3D's timings exclude its segmentation, fruitmesh's exclude its own.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402 (after the thread setting, which OpenMP reads at load)
import open3d as o3d  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import open3d_chain as chain  # noqa: E402

FRUITMESH_METHODS = ["hull", "mirror-hull", "alpha", "mirror-alpha", "wrap", "mirror-wrap",
                     "poisson", "mirror-poisson", "afront", "mirror-afront", "heightfield"]
ALPHA_SPACINGS = 4.0            # fruitmesh's alpha_radius_spacings
BALL_RADII_SPACINGS = (1.0, 2.0, 4.0)
POISSON_DEPTH = 8               # Open3D's default octree depth
NORMAL_NEIGHBOURS = 30


def completed_fruit(path):
    """bench/open3d_chain.py's segmentation and mirror completion, returning the points."""
    cloud = o3d.io.read_point_cloud(path)
    plane, _ = cloud.segment_plane(chain.PLANE_THRESHOLD_M, 3, 1000)
    normal, d = np.asarray(plane[:3]), plane[3]
    scale = np.linalg.norm(normal)
    normal, d = normal / scale, d / scale
    if d < 0:
        normal, d = -normal, -d
    points = np.asarray(cloud.points)
    above = points[(points @ normal + d) > 2 * chain.PLANE_THRESHOLD_M]
    fruit = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(above))
    fruit, _ = fruit.remove_statistical_outlier(chain.SOR_NEIGHBOURS, chain.SOR_STD_RATIO)
    labels = np.asarray(fruit.cluster_dbscan(chain.DBSCAN_EPS_M, chain.DBSCAN_MIN_POINTS))
    pts = np.asarray(fruit.points)
    best, best_distance = None, np.inf
    for label in set(labels.tolist()) - {-1}:
        members = pts[labels == label]
        centre = members.mean(axis=0)
        distance = np.hypot(centre[0], centre[1])
        if distance < best_distance:
            best, best_distance = members, distance
    if best is None:
        raise RuntimeError("no cluster")
    local, _, centroid = chain.fruit_frame(best, -normal)
    z_plane = np.dot(centroid, normal) + d
    return chain.mirror_complete(local, z_plane)


def median_spacing(pcd):
    distances = np.asarray(pcd.compute_nearest_neighbor_distance())
    return float(np.median(distances))


def open3d_strategies(points):
    """{name: (ms, watertight, volume_cm3 or None)} for Open3D's three surfaces."""
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    spacing = median_spacing(pcd)
    out = {}

    def measure(name, make):
        start = time.perf_counter()
        mesh = make()
        ms = (time.perf_counter() - start) * 1e3
        watertight = bool(mesh.is_watertight()) and bool(mesh.is_orientable())
        volume = abs(mesh.get_volume()) * 1e6 if watertight else None
        out[name] = (ms, watertight, volume)

    measure("o3d-alpha", lambda: o3d.geometry.TriangleMesh.create_from_point_cloud_alpha_shape(
        pcd, ALPHA_SPACINGS * spacing))
    # Normals are part of what Poisson and ball pivoting need, so they are in their time.
    def with_normals():
        copy = o3d.geometry.PointCloud(pcd)
        copy.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(NORMAL_NEIGHBOURS))
        copy.orient_normals_towards_camera_location(points.mean(axis=0))
        copy.normals = o3d.utility.Vector3dVector(-np.asarray(copy.normals))  # outward
        return copy
    measure("o3d-poisson", lambda: o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(
        with_normals(), depth=POISSON_DEPTH)[0])
    radii = o3d.utility.DoubleVector([r * spacing for r in BALL_RADII_SPACINGS])
    measure("o3d-ball-pivoting",
            lambda: o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(
                with_normals(), radii))
    return out


def fruitmesh_strategy(binary, path, method):
    """(ms of the strategy's stage, watertight, volume_cm3) or None when it failed."""
    run = subprocess.run([binary, "estimate", path, "--method", method, "--json"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        return None
    result = json.loads(run.stdout)
    timings = result["timings_ms"]
    stage = next(s for s in ("hull", "alpha", "wrap", "poisson", "afront", "heightfield")
                 if s in timings)
    return timings[stage], bool(result["watertight"]), result["volume_cm3"]


def summary(rows):
    """rows: list of (ms, watertight, rel_error or None), one per attempted sample."""
    ms = [r[0] for r in rows if r is not None]
    errors = [r[2] for r in rows if r is not None and r[1] and r[2] is not None]
    tight = sum(1 for r in rows if r is not None and r[1])
    return {
        "samples": len(rows),
        "median_ms": statistics.median(ms) if ms else None,
        "watertight_rate": tight / len(rows) if rows else None,
        "bias": statistics.mean(errors) if errors else None,
        "spread": statistics.stdev(errors) if len(errors) > 1 else None,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("manifest")
    parser.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    parser.add_argument("--every", type=int, default=7)
    parser.add_argument("--json", help="also write the summary here")
    args = parser.parse_args()

    folder = os.path.dirname(os.path.abspath(args.manifest))
    with open(args.manifest, newline="") as f:
        samples = list(csv.DictReader(f))[:: args.every]
    results = {}
    for k, sample in enumerate(samples):
        path = os.path.join(folder, sample["file"])
        truth = float(sample["volume_cm3"])
        for method in FRUITMESH_METHODS:
            r = fruitmesh_strategy(args.fruitmesh, path, method)
            results.setdefault("fruitmesh " + method, []).append(
                None if r is None else (r[0], r[1], r[2] / truth - 1.0))
        try:
            points = completed_fruit(path)
            for name, (ms, tight, volume) in open3d_strategies(points).items():
                results.setdefault(name, []).append(
                    (ms, tight, None if volume is None else volume / truth - 1.0))
        except RuntimeError:
            for name in ("o3d-alpha", "o3d-poisson", "o3d-ball-pivoting"):
                results.setdefault(name, []).append(None)
        print(f"{k + 1}/{len(samples)}", file=sys.stderr, end="\r")
    table = {name: summary(rows) for name, rows in results.items()}
    print(f"{len(samples)} clouds of {args.manifest} (every {args.every}th), one thread each")
    print(f"{'strategy':28} {'median_ms':>10} {'watertight':>11} {'bias':>8} {'spread':>8}")
    fmt = lambda v, f: "-" if v is None else f.format(v)  # noqa: E731
    for name, s in table.items():
        print(f"{name:28} {fmt(s['median_ms'], '{:.1f}'):>10} "
              f"{fmt(s['watertight_rate'], '{:.0%}'):>11} {fmt(s['bias'], '{:+.2%}'):>8} "
              f"{fmt(s['spread'], '{:.2%}'):>8}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(table, f, indent=2)


if __name__ == "__main__":
    main()
