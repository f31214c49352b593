#!/usr/bin/env python3
"""Pose accuracy of `fruitmesh register` on a pile dataset written by `fruitmesh scan --pile`.

For every view in DIR/poses.json it runs `fruitmesh register --template MESH --scene CLOUD
--json`, matches each true object to the nearest detected centre, and reports per view and in
total: found (translation error < 5 mm and long-axis error < 5 deg) among the objects with at
least half their surface visible, the mean errors over those found, and the time per scene.

Errors: translation = distance between the template centroid mapped by the true and by the
estimated T_camera_model; long axis = angle between the template's long axis (both from the
command's `template_model`) turned by the two rotations (signed axis, so an end-to-end flip
counts as 180 deg).

Full rotation error: the angle of R_est R_true^T, for the reported pose and, when the command
reports `alternatives`, the smallest over the pose and its alternatives. A pose is "covered" when
its full rotation is within ROTATION_OK_DEG, or an alternative is, or its error is within
COVER_SIGMAS times its `axis_ambiguity.sigma_deg`. Calibration of that sigma: the share of
found objects whose rotation error is within one and two sigmas (a Gaussian gives 68% and
95%). Position and the three angles (euler_deg, R = Rz Ry Rx) are also given component by
component as paper 001's Table 6 does: mean absolute errors over the objects found.
Duplicates: detections whose nearest true object is already the nearest of another detection
within TRANSLATION_OK_MM.

Visible fraction of a true object = its pixels in DIR/labels/VIEW.png (label 2 + k) over the
pixels its silhouette would cover unoccluded: the distinct pixels hit by the truth mesh's
vertices projected with the view's intrinsics (the mesh's ~8,000 vertices are several per
pixel at 0.6 m, so the projection fills the silhouette). Pixels lost to sensor dropout count
as hidden, which makes the figure slightly low (a few per cent at the rim).

Python 3 standard library only.
"""

import argparse
import json
import math
import os
import struct
import subprocess
import sys
import time
import zlib

TRANSLATION_OK_MM = 5.0
AXIS_OK_DEG = 5.0
MIN_VISIBLE = 0.5
ROTATION_OK_DEG = 10.0
COVER_SIGMAS = 2.0


def read_png8(path, channels):
    """8-bit greyscale (channels 1) or RGB (channels 3) PNG to (width, height, bytes)."""
    colour_type = {1: 0, 3: 2}[channels]
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(path + ": not a PNG")
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour != colour_type:
                raise ValueError(path + ": expected 8-bit " + ("greyscale" if channels == 1 else "RGB"))
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride = zlib.decompress(idat), channels * width
    out, prev = bytearray(stride * height), bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        row = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = row[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 1:
                row[x] = (row[x] + a) & 255
            elif f == 2:
                row[x] = (row[x] + b) & 255
            elif f == 3:
                row[x] = (row[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[x] = (row[x] + pred) & 255
        out[y * stride:(y + 1) * stride] = row
        prev = row
    return width, height, bytes(out)


def read_ply_vertices(path):
    """Vertex positions of a PLY mesh (ascii or binary little endian, float or double)."""
    data = open(path, "rb").read()
    end = data.index(b"end_header") + len(b"end_header")
    end = data.index(b"\n", end) + 1
    header = data[:end].decode("ascii").splitlines()
    fmt, count, props, in_vertex = "", 0, [], False
    for line in header:
        w = line.split()
        if w[:1] == ["format"]:
            fmt = w[1]
        elif w[:1] == ["element"]:
            in_vertex = w[1] == "vertex"
            if in_vertex:
                count = int(w[2])
        elif w[:1] == ["property"] and in_vertex:
            props.append(w[1])
    codes = {"float": "f", "float32": "f", "double": "d", "float64": "d"}
    if fmt == "ascii":
        lines = data[end:].decode("ascii").split("\n")[:count]
        return [tuple(float(v) for v in ln.split()[:3]) for ln in lines]
    if fmt != "binary_little_endian":
        raise ValueError(path + ": unsupported PLY format " + fmt)
    rec = "<" + "".join(codes[p] for p in props)
    size = struct.calcsize(rec)
    return [struct.unpack_from(rec, data, end + i * size)[:3] for i in range(count)]


def apply(T, p):
    return [sum(T[r][c] * p[c] for c in range(3)) + T[r][3] for r in range(3)]


def rotate(T, v):
    return [sum(T[r][c] * v[c] for c in range(3)) for r in range(3)]


def silhouette_pixels(vertices, T, K):
    seen = set()
    for v in vertices:
        x, y, z = apply(T, v)
        if z <= 0:
            continue
        u = int(round(K["fx"] * x / z + K["cx"]))
        w = int(round(K["fy"] * y / z + K["cy"]))
        if 0 <= u < K["width"] and 0 <= w < K["height"]:
            seen.add((u, w))
    return len(seen)


def angle_deg(a, b):
    dot = sum(x * y for x, y in zip(a, b))
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    return math.degrees(math.acos(max(-1.0, min(1.0, dot / (na * nb)))))


def rotation_deg(A, B):
    """Angle of the rotation between the 3x3 parts of two 4x4 transforms, degrees."""
    trace = sum(A[r][c] * B[r][c] for r in range(3) for c in range(3))  # tr(A B^T)
    return math.degrees(math.acos(max(-1.0, min(1.0, (trace - 1.0) / 2.0))))


def euler_deg(T):
    """(beta, psi, omega) about x, y, z with R = Rz Ry Rx, as fruitmesh's euler_deg."""
    psi = math.asin(max(-1.0, min(1.0, -T[2][0])))
    return (math.degrees(math.atan2(T[2][1], T[2][2])), math.degrees(psi),
            math.degrees(math.atan2(T[1][0], T[0][0])))


def wrapped(a):
    return (a + 180.0) % 360.0 - 180.0


def found(rows):
    """(eligible, found) rows: at least MIN_VISIBLE visible; of those, within both bounds."""
    eligible = [r for r in rows if r["visible"] >= MIN_VISIBLE]
    ok = [r for r in eligible if r["t_mm"] is not None and r["t_mm"] < TRANSLATION_OK_MM
          and r["axis_deg"] < AXIS_OK_DEG and r.get("label_ok") is not False]
    return eligible, ok


def evaluate_view(root, view, truth, result, mesh_cache):
    stem = os.path.splitext(os.path.basename(view))[0]
    model = result["template_model"]
    c, axis = model["centroid_m"], model["long_axis"]
    # Mixed piles: each object's own template, keyed by the file it was given as.
    models = {t["file"]: t for t in result.get("templates", [])}

    def template_of(obj_or_mesh):
        t = models.get(obj_or_mesh)
        return (t["centroid_m"], t["long_axis"]) if t else (c, axis)
    K = json.load(open(os.path.join(root, "depth", stem + ".json")))
    width, height, labels = read_png8(os.path.join(root, "labels", stem + ".png"), 1)
    counts = {}
    for v in labels:
        counts[v] = counts.get(v, 0) + 1
    estimates = [(apply(o["T_camera_model"], template_of(o.get("template"))[0]), o)
                 for o in result["objects"]]
    rows, claimed = [], {}
    for k, obj in enumerate(truth["objects"]):
        mesh = os.path.join(root, obj["mesh"])
        if mesh not in mesh_cache:
            mesh_cache[mesh] = read_ply_vertices(mesh)
        T = obj["T_camera_model"]
        full = silhouette_pixels(mesh_cache[mesh], T, K)
        visible = min(1.0, counts.get(2 + k, 0) / full) if full else 0.0
        c_true, axis_true = template_of(mesh) if models else (c, axis)
        centre = apply(T, c_true)
        true_axis = rotate(T, axis_true)
        row = {"object": k, "visible": visible, "t_mm": None, "axis_deg": None}
        best = None
        for j, (est_centre, o) in enumerate(estimates):
            d = math.dist(centre, est_centre) * 1e3
            if best is None or d < best[0]:
                best = (d, j, o, est_centre)
        if best:
            d, j, o, est_centre = best
            E = o["T_camera_model"]
            alternatives = [a["T_camera_model"] for a in o.get("alternatives", [])]
            rot = rotation_deg(E, T)
            row.update({
                "t_mm": d,
                "axis_deg": angle_deg(true_axis, rotate(E, axis_true)),
                "label_ok": o.get("template", mesh) == mesh if models else None,
                "rot_deg": rot,
                "rot_alt_deg": min([rot] + [rotation_deg(A, T) for A in alternatives]),
                "alternatives": [[rotation_deg(a["T_camera_model"], T), a["score"]]
                                 for a in o.get("alternatives", [])],
                "score": o.get("score"),
                "support": o.get("support"),
                "sigma_deg": o.get("axis_ambiguity", {}).get("sigma_deg"),
                "dxyz_mm": [1e3 * abs(a - b) for a, b in zip(est_centre, centre)],
                "deuler_deg": [abs(wrapped(a - b)) for a, b in zip(euler_deg(E), euler_deg(T))],
            })
            if d < TRANSLATION_OK_MM:
                claimed[j] = claimed.get(j, 0) + 1
        rows.append(row)
    # A detection nearest to no true object within the bound, or the nearest of two, counts once
    # per extra claim; detections left unclaimed are not duplicates (they are counted apart).
    for row in rows:
        row["duplicates"] = 0
    if rows:
        near = [0] * len(estimates)
        for j, (est_centre, _) in enumerate(estimates):
            d_min, k_min = min((math.dist(apply(o["T_camera_model"], template_of(
                os.path.join(root, o["mesh"]))[0] if models else c), est_centre) * 1e3, k)
                for k, o in enumerate(truth["objects"]))
            if d_min < TRANSLATION_OK_MM:
                near[j] = k_min + 1
        taken = {}
        for k in near:
            if k:
                taken[k] = taken.get(k, 0) + 1
        rows[0]["duplicates"] = sum(n - 1 for n in taken.values())
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", help="folder written by fruitmesh scan --pile")
    ap.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    ap.add_argument("--template", help="template mesh (default: the dataset's first mesh)")
    ap.add_argument("--all-templates", action="store_true",
                    help="give every mesh of the dataset as a template (mixed piles); found then "
                         "also needs the right template label")
    ap.add_argument("--count", type=int, help="pass --count N to fruitmesh register")
    ap.add_argument("--extra", default="", help="more arguments for fruitmesh register")
    ap.add_argument("--json", action="store_true", help="print one JSON summary")
    ap.add_argument("--objects-out", help="write every true object's row (errors, sigma) as JSON")
    args = ap.parse_args()
    poses = json.load(open(os.path.join(args.dataset, "poses.json")))
    mesh_cache = {}
    all_rows, times, detect_ms = [], [], []
    for view in sorted(poses):
        truth = poses[view]
        if args.all_templates:
            meshes = sorted({os.path.join(args.dataset, o["mesh"]) for t in poses.values()
                             for o in t["objects"]})
        else:
            meshes = [args.template or os.path.join(args.dataset, truth["objects"][0]["mesh"])]
        cmd = [args.fruitmesh, "register", "--scene", os.path.join(args.dataset, view), "--json"]
        for m in meshes:
            cmd += ["--template", m]
        cmd += args.extra.split()
        if args.count:
            cmd += ["--count", str(args.count)]
        start = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = (time.perf_counter() - start) * 1e3
        if proc.returncode != 0:
            print(view + ": " + proc.stderr.strip(), file=sys.stderr)
            continue
        result = json.loads(proc.stdout)
        rows = evaluate_view(args.dataset, view, truth, result, mesh_cache)
        times.append(wall)
        detect_ms.append(result["timings_ms"]["detect"])
        eligible, ok = found(rows)
        if not args.json:
            errs = " ".join("%d:%.0f%%/%s/%s/%s" % (
                r["object"], 100 * r["visible"],
                "-" if r["t_mm"] is None else "%.1fmm" % r["t_mm"],
                "-" if r["axis_deg"] is None else "%.1fdeg" % r["axis_deg"],
                "-" if r["t_mm"] is None else "rot%.0f(alt%.0f,s%.1f)" % (
                    r["rot_deg"], r["rot_alt_deg"], r["sigma_deg"] or 0)) for r in rows)
            print("%s: %d found of %d eligible, %d detected, detect %.1f ms, wall %.0f ms | %s" % (
                view, len(ok), len(eligible), len(result["objects"]),
                result["timings_ms"]["detect"], wall, errs))
        all_rows += rows
    if args.objects_out:
        with open(args.objects_out, "w") as f:
            json.dump(all_rows, f, indent=1)
    eligible, ok = found(all_rows)
    rotation_ok = [r for r in ok if r["rot_deg"] < ROTATION_OK_DEG]
    uncovered = [r for r in ok if r["rot_deg"] >= ROTATION_OK_DEG
                 and r["rot_alt_deg"] >= ROTATION_OK_DEG
                 and not (r["sigma_deg"] is not None and r["rot_deg"] <= COVER_SIGMAS * r["sigma_deg"])]
    with_sigma = [r for r in ok if r["sigma_deg"]]

    def within(n):
        return (sum(1 for r in with_sigma if r["rot_deg"] <= n * r["sigma_deg"]) / len(with_sigma)
                if with_sigma else None)

    def mean_of(key, i):
        return sum(r[key][i] for r in ok) / len(ok) if ok else None

    summary = {
        "views": len(times),
        "objects": len(all_rows),
        "eligible": len(eligible),
        "found": len(ok),
        "found_rate": len(ok) / len(eligible) if eligible else None,
        "mean_translation_mm": sum(r["t_mm"] for r in ok) / len(ok) if ok else None,
        "mean_axis_deg": sum(r["axis_deg"] for r in ok) / len(ok) if ok else None,
        "rotation_ok": len(rotation_ok),
        "rotation_ok_rate": len(rotation_ok) / len(ok) if ok else None,
        "uncovered": len(uncovered),
        "within_1_sigma": within(1),
        "within_2_sigma": within(2),
        "mean_abs_xyz_mm": [mean_of("dxyz_mm", i) for i in range(3)],
        "mean_abs_euler_deg": [mean_of("deuler_deg", i) for i in range(3)],
        "mean_rotation_deg": sum(r["rot_deg"] for r in ok) / len(ok) if ok else None,
        "duplicates": sum(r["duplicates"] for r in all_rows),
        "wrong_labels": sum(1 for r in eligible if r.get("label_ok") is False
                            and r["t_mm"] < TRANSLATION_OK_MM),
        "mean_detect_ms": sum(detect_ms) / len(detect_ms) if detect_ms else None,
        "mean_wall_ms": sum(times) / len(times) if times else None,
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print("found %d of %d eligible (visible >= %.0f%%): %.1f%%; mean translation %.2f mm, "
              "long axis %.2f deg; detect %.1f ms/scene, wall %.0f ms/scene" % (
                  summary["found"], summary["eligible"], 100 * MIN_VISIBLE,
                  100 * (summary["found_rate"] or 0), summary["mean_translation_mm"] or math.nan,
                  summary["mean_axis_deg"] or math.nan, summary["mean_detect_ms"] or math.nan,
                  summary["mean_wall_ms"] or math.nan))
        print("full rotation within %.0f deg: %d of %d found (%.1f%%); off and not covered by an "
              "alternative or %.0f sigma: %d; rotation error within 1 / 2 sigma: %s / %s; "
              "duplicates: %d; wrong template labels: %d" % (
                  ROTATION_OK_DEG, summary["rotation_ok"], summary["found"],
                  100 * (summary["rotation_ok_rate"] or 0), COVER_SIGMAS, summary["uncovered"],
                  "-" if summary["within_1_sigma"] is None else "%.0f%%" % (100 * summary["within_1_sigma"]),
                  "-" if summary["within_2_sigma"] is None else "%.0f%%" % (100 * summary["within_2_sigma"]),
                  summary["duplicates"], summary["wrong_labels"]))
        if ok:
            print("mean absolute errors over the found: x %.2f y %.2f z %.2f mm; beta %.2f psi %.2f "
                  "omega %.2f deg; full rotation %.2f deg" % (
                      *summary["mean_abs_xyz_mm"], *summary["mean_abs_euler_deg"],
                      summary["mean_rotation_deg"]))


if __name__ == "__main__":
    main()
