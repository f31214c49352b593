#!/usr/bin/python3
"""Pear-pile pose matching on Open3D beside `fruitmesh register`, same scenes, same metric.

    /usr/bin/python3 bench/open3d_register.py DATASET [--fruitmesh build/apps/fruitmesh/fruitmesh]
        [--limit N]

DATASET is a folder written by `fruitmesh scan --pile N`. For every view, Open3D runs the
textbook chain: segment_plane, voxel_down_sample, estimate_normals, compute_fpfh_feature,
registration_ransac_based_on_feature_matching (mutual filter, edge-length 0.9 and distance
checkers, 100,000 iterations at 0.999 confidence), registration_icp point-to-plane, then removes
the scene points the pose explains and repeats, as many times as the view has fruit (it is
told the count; fruitmesh is not). Every length follows the template's size as fruitmesh's
do: voxel 4% of the template's bounding-box diagonal, normal radius 2 voxels, FPFH radius 5.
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


def open3d_poses(scene_path, model, model_fpfh, voxel, count):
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
            model, rest, model_fpfh, rest_fpfh, True, 1.5 * voxel,
            reg.TransformationEstimationPointToPoint(False), 3,
            [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
             reg.CorrespondenceCheckerBasedOnDistance(1.5 * voxel)],
            reg.RANSACConvergenceCriteria(100000, 0.999))
        fine = reg.registration_icp(model, rest, 1.5 * voxel, coarse.transformation,
                                    reg.TransformationEstimationPointToPlane())
        T = fine.transformation
        poses.append(T.tolist())
        posed = o3d.geometry.PointCloud(model).transform(T)
        d = np.asarray(rest.compute_point_cloud_distance(posed))
        rest = rest.select_by_index(np.nonzero(d > 1.5 * voxel)[0].tolist())
    return poses


def score(root, view, truth, objects, template_model, cache):
    result = {"objects": [{"T_camera_model": T} for T in objects],
              "template_model": template_model}
    eligible, ok = ev.found(ev.evaluate_view(root, view, truth, result, cache))
    return len(eligible), ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    ap.add_argument("--limit", type=int, default=0, help="only the first N views")
    args = ap.parse_args()
    poses = json.load(open(os.path.join(args.dataset, "poses.json")))
    views = sorted(poses)[:args.limit or None]
    cache = {}
    model = None
    totals = {"o3d": [0, [], []], "fm": [0, [], []]}  # eligible, found rows, ms
    print("%-32s %18s %18s" % ("view", "Open3D found / ms", "fruitmesh found / ms"))
    for view in views:
        truth = poses[view]
        mesh_path = os.path.join(args.dataset, truth["objects"][0]["mesh"])
        scene_path = os.path.join(args.dataset, view)
        start = time.perf_counter()
        out = subprocess.run([args.fruitmesh, "register", "--template", mesh_path, "--scene",
                              scene_path, "--json"], capture_output=True, text=True, check=True)
        fm_ms = (time.perf_counter() - start) * 1e3
        fm = json.loads(out.stdout)
        template_model = fm["template_model"]
        if model is None:
            voxel = template_model["feature_spacing_m"]
            mesh = o3d.io.read_triangle_mesh(mesh_path)
            o3d.utility.random.seed(1)  # the sampling and RANSAC draws are then reproducible
            model = mesh.sample_points_uniformly(number_of_points=20000)
            model = model.voxel_down_sample(voxel)
            model_fpfh = fpfh_of(model, voxel)
        start = time.perf_counter()
        o3d_objects = open3d_poses(scene_path, model, model_fpfh, voxel, len(truth["objects"]))
        o3d_ms = (time.perf_counter() - start) * 1e3
        line = []
        for key, objects, ms in (("o3d", o3d_objects, o3d_ms),
                                 ("fm", [o["T_camera_model"] for o in fm["objects"]], fm_ms)):
            eligible, ok = score(args.dataset, view, truth, objects, template_model, cache)
            totals[key][0] += eligible
            totals[key][1] += ok
            totals[key][2].append(ms)
            line.append("%d/%d %6.0f" % (len(ok), eligible, ms))
        print("%-32s %18s %18s" % (view, line[0], line[1]))
    timed = {"o3d": "one thread, scene loading included, template prepared once",
             "fm": "the whole process: start-up, loading, template, detection"}
    for key, name in (("o3d", "Open3D"), ("fm", "fruitmesh")):
        eligible, ok, ms = totals[key]
        print("%s: found %d of %d eligible (%.1f%%), mean translation %.2f mm, long axis "
              "%.2f deg, %.0f ms per scene (%s)" % (
                  name, len(ok), eligible, 100.0 * len(ok) / max(1, eligible),
                  sum(r["t_mm"] for r in ok) / max(1, len(ok)),
                  sum(r["axis_deg"] for r in ok) / max(1, len(ok)), sum(ms) / max(1, len(ms)),
                  timed[key]))
    print("per-scene time ratio Open3D / fruitmesh: %.1f" % (
        sum(totals["o3d"][2]) / max(1e-9, sum(totals["fm"][2]))))


if __name__ == "__main__":
    main()
