#!/usr/bin/python3
"""The paper-000 chain on Open3D, its thresholds tuned on the fit half, beside fruitmesh.

    /usr/bin/python3 bench/open3d_chain.py MANIFEST.csv [--fruitmesh build/apps/fruitmesh/fruitmesh]
        [--split fruit|alternate] [--limit N] [--method NAME] [--json OUT]

Open3D's chain, per cloud: segment_plane (RANSAC, 3 points, 1000 iterations, seeded so that a
run repeats), the points more than a band above that plane, remove_statistical_outlier (20
neighbours), cluster_dbscan (10 points) keeping the largest cluster, the paper's mirror
completion (Sec. IV-B, in numpy exactly as fruitmesh's lib/complete does it) and
compute_convex_hull; the hull's volume and the centroid's depth feed method2 (M = k1 V + k2 D,
eq. 12, least squares without intercept).

Protocol:
1. Split. The manifest's rows (after --limit) are split once, as `fruitmesh evaluate` splits:
   `fruit` (default) puts alternate fruit_ids (in order of first appearance) in the fit and the
   test half, `alternate` alternates rows. The split is made on the manifest, before either
   chain runs, so which view is in which half does not depend on which views a chain failed.
2. Search, on the fit half only. Every combination of
       plane distance threshold     2, 3, 4, 6 mm
       band above the plane         1, 2, 3 plane thresholds
       SOR std ratio                1, 2, 3
       DBSCAN eps                   3, 5, 8 mm
       mirror tolerance             0.1, 0.5 mm
   (216 in all; the hand-set thresholds of the untuned chain, 4 mm, 2, 3, 5 mm, 0.1 mm, are one
   of them) runs on every fit-half view. The search is exhaustive; it is affordable because
   each stage runs once per setting of the thresholds it depends on (the plane fit once per
   plane threshold, the SOR once per plane, band and ratio, and so on), nested per cloud.
   Objective: method2 fitted on the fit half's measured views and predicting those same
   views; the fraction of all fit-half views (a view the chain failed on counts as a miss)
   predicted within 5% of its mass, ties broken by the fraction within 10%, remaining ties by
   the first in the order above. The chosen thresholds and their objective are printed, with
   the hand-set thresholds' objective for comparison.
3. Evaluation. The tuned chain runs afresh on every view, timed per cloud (load included, one
   OpenMP thread), and `fruitmesh batch --jobs 1` runs on the same manifest (with --method
   NAME if given, else fruitmesh's default method). On the views both chains measured, each
   chain's method2 is fitted on the fit half and its PCW at 0.05..0.30 measured on the test
   half; the volume error against the manifest's volume_cm3 (mean and sd of V_est / V - 1) is
   over the same test-half views. Median ms per cloud is over every view a chain measured.
--json OUT writes the chosen thresholds, the objectives, and both chains' PCWs, volume error
and median ms.
"""
import argparse
import csv
import itertools
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass

# One core for Open3D, as `fruitmesh batch --jobs 1` has: its OpenMP loops (DBSCAN, normals)
# would otherwise take the second core and make the ratio a measure of the machine's load.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402 (after the thread setting, which OpenMP reads at load)
import open3d as o3d  # noqa: E402

# The untuned chain's hand-set thresholds (SR300-like noise at 0.25-0.45 m); the search's grid
# contains them, and bench/open3d_strategies.py segments with them.
PLANE_THRESHOLD_M = 0.004
SOR_NEIGHBOURS, SOR_STD_RATIO = 20, 3.0
DBSCAN_EPS_M, DBSCAN_MIN_POINTS = 0.005, 10
MIRROR_TOLERANCE_M, MIRROR_MAX_ITERATIONS = 1e-4, 50
HAND_SET_BAND_PLANES = 2.0

PLANE_GRID_M = (0.002, 0.003, 0.004, 0.006)
BAND_GRID_PLANES = (1.0, 2.0, 3.0)
SOR_GRID_STD_RATIO = (1.0, 2.0, 3.0)
DBSCAN_GRID_EPS_M = (0.003, 0.005, 0.008)
MIRROR_GRID_TOLERANCE_M = (1e-4, 5e-4)

PLANE_RANSAC_SEED = 0
MIN_FRUIT_POINTS = 50
PCW_TOLERANCES = (0.05, 0.10, 0.15, 0.20, 0.25, 0.30)


@dataclass(frozen=True)
class Thresholds:
    plane_m: float             # segment_plane's distance threshold
    band_planes: float         # points must lie this many plane thresholds above the plane
    sor_std_ratio: float       # remove_statistical_outlier's std ratio (SOR_NEIGHBOURS)
    dbscan_eps_m: float        # cluster_dbscan's eps (DBSCAN_MIN_POINTS)
    mirror_tolerance_m: float  # the mirror's bisection stops this close to the plane


HAND_SET = Thresholds(PLANE_THRESHOLD_M, HAND_SET_BAND_PLANES, SOR_STD_RATIO, DBSCAN_EPS_M,
                      MIRROR_TOLERANCE_M)


class ChainFailure(RuntimeError):
    pass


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


def mirror_complete(local, z_plane, tolerance_m=MIRROR_TOLERANCE_M):
    """Sec. IV-B: the symmetry plane through P1 (min y), (x_min, y_max, z_mid) and
    (x_max, y_max, z_mid); z_mid bisected in [z_min, z_plane] until the mirrored cloud's
    maximum z is within tolerance_m of the plane."""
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
        if abs(gap) < tolerance_m:
            break
        if gap > 0:
            upper = z_mid
        else:
            lower = z_mid
    return np.vstack([local, mirrored])


def fit_plane(cloud, threshold_m):
    """segment_plane's plane as a unit normal n and offset d (n.p + d = 0), d > 0: the camera
    at the origin on the positive side."""
    o3d.utility.random.seed(PLANE_RANSAC_SEED)
    plane, _ = cloud.segment_plane(threshold_m, 3, 1000)
    normal, d = np.asarray(plane[:3]), plane[3]
    scale = np.linalg.norm(normal)
    normal, d = normal / scale, d / scale
    if d < 0:
        normal, d = -normal, -d
    return normal, d


def remove_outliers(points, std_ratio):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    kept, _ = cloud.remove_statistical_outlier(SOR_NEIGHBOURS, std_ratio)
    return kept


def largest_cluster(cloud, eps_m):
    """The points of cluster_dbscan's largest cluster, or None when every point is noise."""
    labels = np.asarray(cloud.cluster_dbscan(eps_m, DBSCAN_MIN_POINTS))
    if not (labels >= 0).any():
        return None
    return np.asarray(cloud.points)[labels == np.bincount(labels[labels >= 0]).argmax()]


def hull_volume_cm3(points):
    """compute_convex_hull's volume, or None when Open3D finds the hull not watertight."""
    hull, _ = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points)).compute_convex_hull()
    try:
        return hull.get_volume() * 1e6
    except RuntimeError:
        return None


def open3d_volume(path, thresholds):
    """Volume (cm^3) and depth D (m) of the fruit in one view, Open3D's chain."""
    cloud = o3d.io.read_point_cloud(path)
    normal, d = fit_plane(cloud, thresholds.plane_m)
    points = np.asarray(cloud.points)
    above = points[(points @ normal + d) > thresholds.band_planes * thresholds.plane_m]
    if len(above) < MIN_FRUIT_POINTS:
        raise ChainFailure("no fruit above the plane")
    fruit = largest_cluster(remove_outliers(above, thresholds.sor_std_ratio),
                            thresholds.dbscan_eps_m)
    if fruit is None:
        raise ChainFailure("no cluster")
    local, _, centroid = fruit_frame(fruit, -normal)
    z_plane = np.dot(centroid, normal) + d  # distance from the centroid to the plane
    volume_cm3 = hull_volume_cm3(mirror_complete(local, z_plane, thresholds.mirror_tolerance_m))
    if volume_cm3 is None:
        raise ChainFailure("hull not watertight")
    return volume_cm3, centroid[2]


def grid():
    return [Thresholds(*values) for values in itertools.product(
        PLANE_GRID_M, BAND_GRID_PLANES, SOR_GRID_STD_RATIO, DBSCAN_GRID_EPS_M,
        MIRROR_GRID_TOLERANCE_M)]


def grid_volumes(paths):
    """{Thresholds: (volume cm^3, depth m) arrays over paths, NaN where the chain failed} for
    the whole grid; open3d_volume's stages, each run once per setting it depends on."""
    out = {t: (np.full(len(paths), np.nan), np.full(len(paths), np.nan)) for t in grid()}
    for i, path in enumerate(paths):
        cloud = o3d.io.read_point_cloud(path)
        points = np.asarray(cloud.points)
        for plane_m in PLANE_GRID_M:
            normal, d = fit_plane(cloud, plane_m)
            height_m = points @ normal + d
            for band_planes in BAND_GRID_PLANES:
                above = points[height_m > band_planes * plane_m]
                if len(above) < MIN_FRUIT_POINTS:
                    continue
                for sor_std_ratio in SOR_GRID_STD_RATIO:
                    kept = remove_outliers(above, sor_std_ratio)
                    for eps_m in DBSCAN_GRID_EPS_M:
                        fruit = largest_cluster(kept, eps_m)
                        if fruit is None:
                            continue
                        local, _, centroid = fruit_frame(fruit, -normal)
                        z_plane = np.dot(centroid, normal) + d
                        for tolerance_m in MIRROR_GRID_TOLERANCE_M:
                            volume_cm3 = hull_volume_cm3(mirror_complete(local, z_plane, tolerance_m))
                            if volume_cm3 is not None:
                                t = Thresholds(plane_m, band_planes, sor_std_ratio, eps_m, tolerance_m)
                                out[t][0][i], out[t][1][i] = volume_cm3, centroid[2]
    return out


def fit_method2(volume, depth, mass):
    design = np.stack([volume, depth], axis=1)
    coefficients, *_ = np.linalg.lstsq(design, mass, rcond=None)
    return coefficients


def fit_objective(volume_cm3, depth_m, mass_g):
    """(PCW@0.05, PCW@0.10) of method2 fitted and predicted on the same views, over all of
    them: a view with NaN volume (the chain failed) counts as a miss."""
    ok = ~np.isnan(volume_cm3)
    if ok.sum() < 2:
        return 0.0, 0.0
    k = fit_method2(volume_cm3[ok], depth_m[ok], mass_g[ok])
    error = np.abs(k[0] * volume_cm3[ok] + k[1] * depth_m[ok] - mass_g[ok]) / mass_g[ok]
    return tuple(float(np.sum(error <= t)) / len(mass_g) for t in PCW_TOLERANCES[:2])


def split(ids, kind):
    """Per row: True in the fit half, False in the test half (as fruitmesh's split_samples)."""
    if kind == "alternate":
        return np.array([i % 2 == 0 for i in range(len(ids))])
    order = {}
    for fruit in ids:
        order.setdefault(fruit, len(order))
    return np.array([order[fruit] % 2 == 0 for fruit in ids])


def pcw(predicted, truth):
    error = np.abs(predicted - truth) / truth
    return [float(np.mean(error <= t)) for t in PCW_TOLERANCES]


def test_pcw(volume, depth, mass, fit):
    """Method2 fitted on the fit rows, its PCW on the others."""
    k = fit_method2(volume[fit], depth[fit], mass[fit])
    return pcw(k[0] * volume[~fit] + k[1] * depth[~fit], mass[~fit])


def run_fruitmesh(binary, rows, folder, method):
    """`fruitmesh batch --jobs 1` on rows: its results rows and its wall time (s)."""
    with tempfile.TemporaryDirectory() as tmp:
        # The same samples, with absolute paths, so the manifest can live in the scratch folder.
        manifest = os.path.join(tmp, "manifest.csv")
        with open(manifest, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            writer.writeheader()
            writer.writerows([dict(r, file=os.path.join(folder, r["file"])) for r in rows])
        results = os.path.join(tmp, "results.csv")
        command = [binary, "batch", manifest, "--jobs", "1", "--out", results]
        if method:
            command += ["--method", method]
        start = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall_s = time.perf_counter() - start
        with open(results, newline="") as f:
            return list(csv.DictReader(f)), wall_s


def describe(t):
    return ("plane %.0f mm, band %g x plane (%.0f mm), SOR std ratio %g, DBSCAN eps %.0f mm, "
            "mirror tolerance %.1f mm" % (1e3 * t.plane_m, t.band_planes, 1e3 * t.band_planes * t.plane_m,
                                           t.sor_std_ratio, 1e3 * t.dbscan_eps_m, 1e3 * t.mirror_tolerance_m))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("manifest")
    parser.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    parser.add_argument("--split", default="fruit", choices=("fruit", "alternate"))
    parser.add_argument("--limit", type=int, default=0, help="only the first N samples")
    parser.add_argument("--method", help="fruitmesh batch's --method (default: fruitmesh's own)")
    parser.add_argument("--json", metavar="OUT", help="write the thresholds and results as JSON")
    args = parser.parse_args()

    with open(args.manifest, newline="") as f:
        rows = list(csv.DictReader(f))
    if args.limit:
        rows = rows[: args.limit]
    folder = os.path.dirname(os.path.abspath(args.manifest))
    paths = [os.path.join(folder, r["file"]) for r in rows]
    mass = np.array([float(r["mass_g"]) for r in rows])
    fit = split([r.get("fruit_id", str(i)) for i, r in enumerate(rows)], args.split)
    if fit.all() or not fit.any():
        sys.exit("the %s split of %d rows leaves a half empty" % (args.split, len(rows)))

    # Search on the fit half.
    fit_rows = np.flatnonzero(fit)
    print("searching %d threshold sets on the %d fit-half views ..." % (len(grid()), len(fit_rows)),
          file=sys.stderr)
    start = time.perf_counter()
    volumes = grid_volumes([paths[i] for i in fit_rows])
    objectives = {t: fit_objective(v, d, mass[fit_rows]) for t, (v, d) in volumes.items()}
    search_s = time.perf_counter() - start
    chosen = max(objectives, key=objectives.get)  # max keeps the first of equal objectives
    print("search: %d threshold sets on %d fit-half views, %.0f s" % (len(grid()), len(fit_rows), search_s))
    print("chosen: %s" % describe(chosen))
    print("fit-half objective: PCW@0.05 %.3f, PCW@0.10 %.3f (hand-set thresholds: %.3f, %.3f)"
          % (objectives[chosen] + objectives[HAND_SET]))

    # The tuned chain afresh on every view, timed.
    o3d_volume, o3d_depth = np.full(len(rows), np.nan), np.full(len(rows), np.nan)
    o3d_ms = []
    for i, path in enumerate(paths):
        start = time.perf_counter()
        try:
            o3d_volume[i], o3d_depth[i] = open3d_volume(path, chosen)
        except ChainFailure as e:
            print("open3d: %s: %s" % (rows[i]["file"], e), file=sys.stderr)
            continue
        o3d_ms.append(1e3 * (time.perf_counter() - start))
    o3d_ok = ~np.isnan(o3d_volume)

    fm, fm_wall_s = run_fruitmesh(args.fruitmesh, rows, folder, args.method)
    fm_ok = np.array([r["status"] == "ok" for r in fm])
    fm_volume = np.array([float(r["volume_cm3_est"]) if ok else np.nan for r, ok in zip(fm, fm_ok)])
    fm_depth = np.array([float(r["depth_m"]) if ok else np.nan for r, ok in zip(fm, fm_ok)])
    fm_ms = [float(r["ms"]) for r, ok in zip(fm, fm_ok) if ok]

    both = o3d_ok & fm_ok
    test = both & ~fit
    print("%d clouds (%d failed on Open3D, %d on fruitmesh); %s split: fit on %d, test on %d views "
          "both chains measured; method2 on both chains, fruitmesh --method %s"
          % (len(rows), (~o3d_ok).sum(), (~fm_ok).sum(), args.split, (both & fit).sum(), test.sum(),
             args.method or "(its default)"))
    truth = [r.get("volume_cm3") for r in rows]
    report = {"manifest": os.path.abspath(args.manifest), "split": args.split, "method": args.method,
              "views": len(rows), "fit_views": int((both & fit).sum()), "test_views": int(test.sum()),
              "search": {"threshold_sets": len(grid()), "wall_s": search_s,
                         "chosen": asdict(chosen),
                         "fit_objective": dict(zip(("pcw_0.05", "pcw_0.10"), objectives[chosen])),
                         "hand_set_fit_objective": dict(zip(("pcw_0.05", "pcw_0.10"), objectives[HAND_SET]))}}
    print("%-10s" % "PCW@" + "".join("%8.2f" % t for t in PCW_TOLERANCES))
    for name, volume, depth, ok, ms in (("open3d", o3d_volume, o3d_depth, o3d_ok, o3d_ms),
                                        ("fruitmesh", fm_volume, fm_depth, fm_ok, fm_ms)):
        result = test_pcw(volume[both], depth[both], mass[both], fit[both])
        print("%-10s" % name + "".join("%8.3f" % p for p in result))
        report[name] = {"failed": int((~ok).sum()), "median_ms": statistics.median(ms),
                        "pcw": {"%.2f" % t: p for t, p in zip(PCW_TOLERANCES, result)}}
    if all(truth):
        volume_cm3 = np.array([float(x) for x in truth])
        for name, volume in (("open3d", o3d_volume), ("fruitmesh", fm_volume)):
            rel = volume[test] / volume_cm3[test] - 1
            print("%-10s volume error vs truth (test half): mean %+.2f%%, sd %.2f%%"
                  % (name, 100 * rel.mean(), 100 * rel.std()))
            report[name]["volume_error"] = {"mean": float(rel.mean()), "sd": float(rel.std())}
    o3d_median, fm_median = report["open3d"]["median_ms"], report["fruitmesh"]["median_ms"]
    print("median ms per cloud: open3d %.2f, fruitmesh %.2f (%.1fx faster); fruitmesh batch wall %.1f s"
          % (o3d_median, fm_median, o3d_median / fm_median, fm_wall_s))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")


if __name__ == "__main__":
    main()
