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


def found(rows):
    """(eligible, found) rows: at least MIN_VISIBLE visible; of those, within both bounds."""
    eligible = [r for r in rows if r["visible"] >= MIN_VISIBLE]
    ok = [r for r in eligible if r["t_mm"] is not None and r["t_mm"] < TRANSLATION_OK_MM
          and r["axis_deg"] < AXIS_OK_DEG]
    return eligible, ok


def evaluate_view(root, view, truth, result, mesh_cache):
    stem = os.path.splitext(os.path.basename(view))[0]
    model = result["template_model"]
    c, axis = model["centroid_m"], model["long_axis"]
    K = json.load(open(os.path.join(root, "depth", stem + ".json")))
    width, height, labels = read_png8(os.path.join(root, "labels", stem + ".png"), 1)
    counts = {}
    for v in labels:
        counts[v] = counts.get(v, 0) + 1
    estimates = [(apply(o["T_camera_model"], c), o) for o in result["objects"]]
    rows = []
    for k, obj in enumerate(truth["objects"]):
        mesh = os.path.join(root, obj["mesh"])
        if mesh not in mesh_cache:
            mesh_cache[mesh] = read_ply_vertices(mesh)
        T = obj["T_camera_model"]
        full = silhouette_pixels(mesh_cache[mesh], T, K)
        visible = min(1.0, counts.get(2 + k, 0) / full) if full else 0.0
        centre = apply(T, c)
        true_axis = rotate(T, axis)
        best = None
        for est_centre, o in estimates:
            d = math.dist(centre, est_centre) * 1e3
            if best is None or d < best[0]:
                best = (d, angle_deg(true_axis, rotate(o["T_camera_model"], axis)))
        rows.append({"object": k, "visible": visible,
                     "t_mm": best[0] if best else None, "axis_deg": best[1] if best else None})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", help="folder written by fruitmesh scan --pile")
    ap.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    ap.add_argument("--template", help="template mesh (default: the dataset's first mesh)")
    ap.add_argument("--count", type=int, help="pass --count N to fruitmesh register")
    ap.add_argument("--extra", default="", help="more arguments for fruitmesh register")
    ap.add_argument("--json", action="store_true", help="print one JSON summary")
    args = ap.parse_args()
    poses = json.load(open(os.path.join(args.dataset, "poses.json")))
    mesh_cache = {}
    all_rows, times, detect_ms = [], [], []
    for view in sorted(poses):
        truth = poses[view]
        template = args.template or os.path.join(args.dataset, truth["objects"][0]["mesh"])
        cmd = [args.fruitmesh, "register", "--template", template, "--scene",
               os.path.join(args.dataset, view), "--json"] + args.extra.split()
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
            errs = " ".join("%d:%.0f%%/%s/%s" % (
                r["object"], 100 * r["visible"],
                "-" if r["t_mm"] is None else "%.1fmm" % r["t_mm"],
                "-" if r["axis_deg"] is None else "%.1fdeg" % r["axis_deg"]) for r in rows)
            print("%s: %d found of %d eligible, %d detected, detect %.1f ms, wall %.0f ms | %s" % (
                view, len(ok), len(eligible), len(result["objects"]),
                result["timings_ms"]["detect"], wall, errs))
        all_rows += rows
    eligible, ok = found(all_rows)
    summary = {
        "views": len(times),
        "objects": len(all_rows),
        "eligible": len(eligible),
        "found": len(ok),
        "found_rate": len(ok) / len(eligible) if eligible else None,
        "mean_translation_mm": sum(r["t_mm"] for r in ok) / len(ok) if ok else None,
        "mean_axis_deg": sum(r["axis_deg"] for r in ok) / len(ok) if ok else None,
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


if __name__ == "__main__":
    main()
