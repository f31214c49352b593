#!/usr/bin/python3
"""Pear-pile pose matching on Open3D beside `fruitmesh register`, same scenes, same metric.

    /usr/bin/python3 bench/open3d_register.py DATASET [--fruitmesh build/apps/fruitmesh/fruitmesh]
        [--limit N] [--voxel-factor F] [--distance-factor K] [--json]
    /usr/bin/python3 bench/open3d_register.py --grid DATASET [DATASET ...]

DATASET is a folder written by `fruitmesh scan --pile N`. For every view, Open3D runs the
textbook chain: segment_plane, voxel_down_sample, estimate_normals, compute_fpfh_feature,
registration_ransac_based_on_feature_matching (mutual filter, edge-length 0.9 and distance
checkers, 100,000 iterations at 0.999 confidence), registration_icp point-to-plane, then removes
the scene points the pose explains and repeats, as many times as the view has fruit (it is
told the count; fruitmesh is not). Every length follows the template's size as fruitmesh's
do: a voxel of F times the template's bounding-box diagonal (default 0.04, fruitmesh's feature
voxel), normal radius 2 voxels, FPFH radius 5, RANSAC and ICP distances K voxels (default 1.5).
With --grid, F and K are chosen by grid search (F 0.03, 0.04, 0.05; K 1.0, 1.5, 2.5) for the
most pears found over the given (tune) data sets, and the choice is printed: the peer is tuned
as fruitmesh was, on the tune cells of scripts/register_matrix.py.
Then `fruitmesh register --json` runs on the same view. Both are scored with
scripts/register_eval.py's rule (found: centre error < 5 mm and long-axis error < 5 deg, over
fruit with at least half their silhouette visible) and printed side by side with their
per-scene times (Open3D's on one thread).
"""
import argparse
import json
import os
import subprocess
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402 (after the thread setting, which OpenMP reads at load)
import open3d as o3d  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import register_eval as ev  # noqa: E402


def fpfh_of(pcd, voxel):
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    return o3d.pipelines.registration.compute_fpfh_feature(
        pcd, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))


def open3d_poses(scene_path, model, model_fpfh, voxel, count, distance_factor):
    reg = o3d.pipelines.registration
    scene = o3d.io.read_point_cloud(scene_path)
    _, table = scene.segment_plane(distance_threshold=0.004, ransac_n=3, num_iterations=1000)
    rest = scene.select_by_index(table, invert=True).voxel_down_sample(voxel)
    poses = []
    for _ in range(count):
        if len(rest.points) < 30:
            break
        rest_fpfh = fpfh_of(rest, voxel)
        coarse = reg.registration_ransac_based_on_feature_matching(
            model, rest, model_fpfh, rest_fpfh, True, distance_factor * voxel,
            reg.TransformationEstimationPointToPoint(False), 3,
            [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
             reg.CorrespondenceCheckerBasedOnDistance(distance_factor * voxel)],
            reg.RANSACConvergenceCriteria(100000, 0.999))
        fine = reg.registration_icp(model, rest, distance_factor * voxel, coarse.transformation,
                                    reg.TransformationEstimationPointToPlane())
        T = fine.transformation
        poses.append(T.tolist())
        posed = o3d.geometry.PointCloud(model).transform(T)
        d = np.asarray(rest.compute_point_cloud_distance(posed))
        rest = rest.select_by_index(np.nonzero(d > distance_factor * voxel)[0].tolist())
    return poses


def score(root, view, truth, objects, template_model, cache):
    result = {"objects": [{"T_camera_model": T} for T in objects],
              "template_model": template_model}
    eligible, ok = ev.found(ev.evaluate_view(root, view, truth, result, cache))
    return len(eligible), ok


def run(dataset, fruitmesh, limit, voxel_factor, distance_factor, with_fruitmesh=True,
        verbose=True):
    """Both chains on every view; per-chain totals (eligible, found rows, ms per scene)."""
    poses = json.load(open(os.path.join(dataset, "poses.json")))
    views = sorted(poses)[:limit or None]
    cache = {}
    model = template_model = None
    totals = {"o3d": [0, [], []], "fm": [0, [], []]}
    if verbose:
        print("%-32s %18s %18s" % ("view", "Open3D found / ms", "fruitmesh found / ms"))
    for view in views:
        truth = poses[view]
        mesh_path = os.path.join(dataset, truth["objects"][0]["mesh"])
        scene_path = os.path.join(dataset, view)
        # fruitmesh runs on every view it is compared on; alone, Open3D needs only the template's
        # figures (centroid, long axis, size) for the scoring, from the first view's run.
        if with_fruitmesh or template_model is None:
            start = time.perf_counter()
            out = subprocess.run([fruitmesh, "register", "--template", mesh_path, "--scene",
                                  scene_path, "--json"], capture_output=True, text=True,
                                 check=True)
            fm_ms = (time.perf_counter() - start) * 1e3
            fm = json.loads(out.stdout)
            template_model = fm["template_model"]
        if model is None:
            voxel = voxel_factor * template_model["diameter_m"]
            mesh = o3d.io.read_triangle_mesh(mesh_path)
            o3d.utility.random.seed(1)  # the sampling and RANSAC draws are then reproducible
            model = mesh.sample_points_uniformly(number_of_points=20000)
            model = model.voxel_down_sample(voxel)
            model_fpfh = fpfh_of(model, voxel)
        start = time.perf_counter()
        o3d_objects = open3d_poses(scene_path, model, model_fpfh, voxel, len(truth["objects"]),
                                   distance_factor)
        o3d_ms = (time.perf_counter() - start) * 1e3
        chains = [("o3d", o3d_objects, o3d_ms)]
        if with_fruitmesh:
            chains.append(("fm", [o["T_camera_model"] for o in fm["objects"]], fm_ms))
        line = []
        for key, objects, ms in chains:
            eligible, ok = score(dataset, view, truth, objects, template_model, cache)
            totals[key][0] += eligible
            totals[key][1] += ok
            totals[key][2].append(ms)
            line.append("%d/%d %6.0f" % (len(ok), eligible, ms))
        if verbose:
            print("%-32s %18s %18s" % (view, line[0], line[1] if len(line) > 1 else "-"))
    return totals


def summary(total):
    eligible, ok, ms = total
    rotation_ok = [r for r in ok if r["rot_deg"] < ev.ROTATION_OK_DEG]
    return {"eligible": eligible, "found": len(ok),
            "found_rate": len(ok) / eligible if eligible else None,
            "rotation_ok": len(rotation_ok),
            "rotation_ok_rate": len(rotation_ok) / len(ok) if ok else None,
            "mean_translation_mm": sum(r["t_mm"] for r in ok) / len(ok) if ok else None,
            "mean_axis_deg": sum(r["axis_deg"] for r in ok) / len(ok) if ok else None,
            "mean_abs_xyz_mm": [sum(r["dxyz_mm"][i] for r in ok) / len(ok) if ok else None
                                for i in range(3)],
            "mean_abs_euler_deg": [sum(r["deuler_deg"][i] for r in ok) / len(ok) if ok else None
                                   for i in range(3)],
            "ms_per_scene": sum(ms) / len(ms) if ms else None}


def grid(datasets, fruitmesh, limit):
    best = None
    for voxel_factor in (0.03, 0.04, 0.05):
        for distance_factor in (1.0, 1.5, 2.5):
            found = eligible = 0
            for d in datasets:
                t = run(d, fruitmesh, limit, voxel_factor, distance_factor, False, False)["o3d"]
                eligible += t[0]
                found += len(t[1])
            print("voxel %.2f D, distance %.1f voxels: found %d of %d" % (
                voxel_factor, distance_factor, found, eligible), flush=True)
            if best is None or found > best[0]:
                best = (found, voxel_factor, distance_factor)
    print("chosen: --voxel-factor %.2f --distance-factor %.1f" % best[1:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", nargs="+")
    ap.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    ap.add_argument("--limit", type=int, default=0, help="only the first N views")
    ap.add_argument("--voxel-factor", type=float, default=0.04)
    ap.add_argument("--distance-factor", type=float, default=1.5)
    ap.add_argument("--grid", action="store_true", help="choose the two factors on the data sets")
    ap.add_argument("--json", action="store_true", help="print Open3D's summary as JSON")
    args = ap.parse_args()
    if args.grid:
        grid(args.dataset, args.fruitmesh, args.limit)
        return
    totals = run(args.dataset[0], args.fruitmesh, args.limit, args.voxel_factor,
                 args.distance_factor, not args.json, not args.json)
    if args.json:
        print(json.dumps(summary(totals["o3d"]), indent=2))
        return
    timed = {"o3d": "one thread, scene loading included, template prepared once",
             "fm": "the whole process: start-up, loading, template, detection"}
    for key, name in (("o3d", "Open3D"), ("fm", "fruitmesh")):
        s = summary(totals[key])
        print("%s: found %d of %d eligible (%.1f%%), full rotation within 10 deg %d, mean "
              "translation %.2f mm, long axis %.2f deg, %.0f ms per scene (%s)" % (
                  name, s["found"], s["eligible"], 100.0 * (s["found_rate"] or 0),
                  s["rotation_ok"], s["mean_translation_mm"] or 0, s["mean_axis_deg"] or 0,
                  s["ms_per_scene"] or 0, timed[key]))
    print("per-scene time ratio Open3D / fruitmesh: %.1f" % (
        sum(totals["o3d"][2]) / max(1e-9, sum(totals["fm"][2]))))


if __name__ == "__main__":
    main()
