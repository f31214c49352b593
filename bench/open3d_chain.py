#!/usr/bin/python3
"""The paper-000 chain on Open3D, beside fruitmesh, on the same clouds in the same run.

    /usr/bin/python3 bench/open3d_chain.py MANIFEST.csv [--fruitmesh build/apps/fruitmesh/fruitmesh]
        [--split fruit|alternate] [--limit N]

For every cloud of the manifest, Open3D runs segment_plane, remove_statistical_outlier,
cluster_dbscan, the paper's mirror completion (Sec. IV-B, written here in numpy exactly as
fruitmesh's lib/complete does it) and compute_convex_hull; the volume and depth feed method2
(M = k1 V + k2 D, eq. 12), fitted and tested on the same split as `fruitmesh evaluate`. Then it
runs `fruitmesh batch --jobs 1` over the same manifest and prints, side by side, the PCW of
both chains and their per-cloud times. Open3D's thresholds are tuned to SR300-like noise at
0.25-0.45 m (plane band 4 mm, SOR 20 neighbours at 3 sigma, DBSCAN eps 5 mm).
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time

# One core for Open3D, as `fruitmesh batch --jobs 1` has: its OpenMP loops (DBSCAN, normals)
# would otherwise take the second core and make the ratio a measure of the machine's load.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402 (after the thread setting, which OpenMP reads at load)
import open3d as o3d  # noqa: E402

PLANE_THRESHOLD_M = 0.004   # above 2 sigma of SR300 depth noise at 0.45 m
SOR_NEIGHBOURS, SOR_STD_RATIO = 20, 3.0
DBSCAN_EPS_M, DBSCAN_MIN_POINTS = 0.005, 10
MIRROR_TOLERANCE_M, MIRROR_MAX_ITERATIONS = 1e-4, 50
PCW_TOLERANCES = (0.05, 0.10, 0.15, 0.20, 0.25, 0.30)


def fruit_frame(points, normal):
    """Paper 000 eqs. 4-8: centroid origin, z the plane normal away from the camera, y the
    first principal axis made orthogonal to z, x = y cross z, the 180-degree flip rule."""
    centroid = points.mean(axis=0)
    z = normal / np.linalg.norm(normal)
    if np.dot(z, centroid) < 0:  # the normal must point from the fruit toward the plane
        z = -z
    centred = points - centroid
    eigenvalues, eigenvectors = np.linalg.eigh(np.cov(centred.T))
    for axis in (eigenvectors[:, 2], eigenvectors[:, 1]):
        y = axis - np.dot(axis, z) * z
        if np.linalg.norm(y) > 1e-6:
            break
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    rotation = np.stack([x, y, z], axis=1)  # columns: fruit axes in camera coordinates
    local = centred @ rotation
    # Flip rule: the slice of largest x-span must lie at positive y.
    edges = np.linspace(local[:, 1].min(), local[:, 1].max(), 21)
    best, best_y = -1.0, 0.0
    for i in range(20):
        inside = (local[:, 1] >= edges[i]) & (local[:, 1] <= edges[i + 1])
        if inside.sum() >= 2:
            span = local[inside, 0].max() - local[inside, 0].min()
            if span > best:
                best, best_y = span, 0.5 * (edges[i] + edges[i + 1])
    if best_y < 0:
        local[:, :2] *= -1
        rotation[:, :2] *= -1
    return local, rotation, centroid


def mirror_complete(local, z_plane):
    """Sec. IV-B: the symmetry plane through P1 (min y), (x_min, y_max, z_mid) and
    (x_max, y_max, z_mid); z_mid bisected in [z_min, z_plane] until the mirrored cloud's
    maximum z meets the plane."""
    p1 = local[np.argmin(local[:, 1])]
    x_min, x_max = local[:, 0].min(), local[:, 0].max()
    y_max = local[:, 1].max()
    lower, upper = local[:, 2].min(), z_plane
    mirrored = local
    for _ in range(MIRROR_MAX_ITERATIONS):
        z_mid = 0.5 * (lower + upper)
        p2, p3 = np.array([x_min, y_max, z_mid]), np.array([x_max, y_max, z_mid])
        n = np.cross(p2 - p1, p3 - p1)
        n /= np.linalg.norm(n)
        mirrored = local - 2.0 * np.outer((local - p1) @ n, n)
        gap = mirrored[:, 2].max() - z_plane
        if abs(gap) < MIRROR_TOLERANCE_M:
            break
        if gap > 0:
            upper = z_mid
        else:
            lower = z_mid
    return np.vstack([local, mirrored])


def open3d_volume(path):
    """Volume (cm^3) and depth D (m) of the fruit in one view, Open3D's chain."""
    cloud = o3d.io.read_point_cloud(path)
    plane, inliers = cloud.segment_plane(PLANE_THRESHOLD_M, 3, 1000)
    normal, d = np.asarray(plane[:3]), plane[3]
    scale = np.linalg.norm(normal)
    normal, d = normal / scale, d / scale
    if d < 0:  # orient toward the camera at the origin
        normal, d = -normal, -d
    points = np.asarray(cloud.points)
    above = points[(points @ normal + d) > 2 * PLANE_THRESHOLD_M]
    if len(above) < 50:
        raise RuntimeError("no fruit above the plane")
    fruit = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(above))
    fruit, _ = fruit.remove_statistical_outlier(SOR_NEIGHBOURS, SOR_STD_RATIO)
    labels = np.asarray(fruit.cluster_dbscan(DBSCAN_EPS_M, DBSCAN_MIN_POINTS))
    pts = np.asarray(fruit.points)
    best, best_distance = None, np.inf
    for label in set(labels.tolist()) - {-1}:
        members = pts[labels == label]
        centre = members.mean(axis=0)
        distance = np.hypot(centre[0], centre[1])  # from the optical axis
        if distance < best_distance:
            best, best_distance = members, distance
    if best is None:
        raise RuntimeError("no cluster")
    local, _, centroid = fruit_frame(best, -normal)
    z_plane = np.dot(centroid, normal) + d  # distance from the centroid to the plane
    completed = mirror_complete(local, z_plane)
    hull, _ = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(completed)).compute_convex_hull()
    return hull.get_volume() * 1e6, centroid[2]


def fit_method2(volume, depth, mass):
    design = np.stack([volume, depth], axis=1)
    coefficients, *_ = np.linalg.lstsq(design, mass, rcond=None)
    return coefficients


def split(ids, kind):
    if kind == "alternate":
        return [i % 2 == 0 for i in range(len(ids))]
    order = {}
    for fruit in ids:
        order.setdefault(fruit, len(order))
    return [order[fruit] % 2 == 0 for fruit in ids]


def pcw(predicted, truth):
    error = np.abs(predicted - truth) / truth
    return [float(np.mean(error <= t)) for t in PCW_TOLERANCES]


def evaluate(rows, volume, depth, kind):
    ids = [r.get("fruit_id", str(i)) for i, r in enumerate(rows)]
    mass = np.array([float(r["mass_g"]) for r in rows])
    fit = np.array(split(ids, kind))
    k = fit_method2(volume[fit], depth[fit], mass[fit])
    predicted = k[0] * volume[~fit] + k[1] * depth[~fit]
    return pcw(predicted, mass[~fit])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("manifest")
    parser.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    parser.add_argument("--split", default="fruit", choices=("fruit", "alternate"))
    parser.add_argument("--limit", type=int, default=0, help="only the first N samples")
    args = parser.parse_args()

    with open(args.manifest, newline="") as f:
        rows = list(csv.DictReader(f))
    if args.limit:
        rows = rows[: args.limit]
    folder = os.path.dirname(os.path.abspath(args.manifest))

    o3d_ms, o3d_volume, o3d_depth, keep = [], [], [], []
    for i, row in enumerate(rows):
        start = time.perf_counter()
        try:
            v, d = open3d_volume(os.path.join(folder, row["file"]))
        except RuntimeError as e:
            print("open3d: %s: %s" % (row["file"], e), file=sys.stderr)
            continue
        o3d_ms.append(1e3 * (time.perf_counter() - start))
        o3d_volume.append(v)
        o3d_depth.append(d)
        keep.append(i)

    with tempfile.TemporaryDirectory() as tmp:
        # The same samples, with absolute paths, so the manifest can live in the scratch folder.
        manifest = os.path.join(tmp, "manifest.csv")
        with open(manifest, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            writer.writeheader()
            writer.writerows([dict(r, file=os.path.join(folder, r["file"])) for r in rows])
        results = os.path.join(tmp, "results.csv")
        start = time.perf_counter()
        subprocess.run([args.fruitmesh, "batch", manifest, "--method", "mirror-hull", "--jobs", "1",
                        "--out", results], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        fm_wall = time.perf_counter() - start
        with open(results, newline="") as f:
            fm = list(csv.DictReader(f))

    fm_ok = [r["status"] == "ok" for r in fm]
    both = [i for i in keep if fm_ok[i]]
    position = {i: n for n, i in enumerate(keep)}
    common = [rows[i] for i in both]
    o3d_v = np.array([o3d_volume[position[i]] for i in both])
    o3d_d = np.array([o3d_depth[position[i]] for i in both])
    fm_v = np.array([float(fm[i]["volume_cm3_est"]) for i in both])
    fm_d = np.array([float(fm[i]["depth_m"]) for i in both])
    fm_ms = [float(fm[i]["ms"]) for i in range(len(fm)) if fm_ok[i]]

    print("%d clouds (%d failed on Open3D, %d on fruitmesh); %s split, method2 on both chains"
          % (len(rows), len(rows) - len(keep), fm_ok.count(False), args.split))
    print("%-10s" % "PCW@" + "".join("%8.2f" % t for t in PCW_TOLERANCES))
    for name, v, d in (("open3d", o3d_v, o3d_d), ("fruitmesh", fm_v, fm_d)):
        print("%-10s" % name + "".join("%8.3f" % p for p in evaluate(common, v, d, args.split)))
    truth = [r.get("volume_cm3") for r in common]
    if all(truth):
        t = np.array([float(x) for x in truth])
        for name, v in (("open3d", o3d_v), ("fruitmesh", fm_v)):
            rel = v / t - 1
            print("%-10s volume error vs truth: mean %+.2f%%, sd %.2f%%" % (name, 100 * rel.mean(), 100 * rel.std()))
    o3d_median, fm_median = statistics.median(o3d_ms), statistics.median(fm_ms)
    print("median ms per cloud: open3d %.2f, fruitmesh %.2f (%.1fx faster); fruitmesh batch wall %.1f s"
          % (o3d_median, fm_median, o3d_median / fm_median, fm_wall))


if __name__ == "__main__":
    main()
