#!/usr/bin/env python3
"""Draws `fruitmesh register`'s detections on a pile view's RGB image.

    python3 scripts/register_draw.py DATASET VIEW OUT.png [--fruitmesh BIN]

VIEW is a cloud path as poses.json keys it (clouds/pile01_h0.60_r000.ply). Every detected
pear's template vertices, posed by its T_camera_model and projected with the view's
intrinsics, are tinted over the image (one colour per pick-order rank: 1 red, 2 orange,
3 yellow, 4 green, 5 blue, then purple) and its pick order is written at its centre; the
true centres are small white crosses. The image is cropped to the pile and enlarged twice.
Python 3 standard library only.
"""

import argparse
import json
import os
import struct
import subprocess
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import register_eval as ev  # noqa: E402

COLOURS = [(230, 40, 40), (240, 140, 20), (235, 215, 30), (40, 190, 60), (40, 110, 230),
           (160, 60, 200)]
# 3x5 digits, rows top to bottom, bits left to right.
DIGITS = ["111101101101111", "010110010010111", "111001111100111", "111001111001111",
          "101101111001001", "111100111001111", "111100111101111", "111001001001001",
          "111101111101111", "111101111001111"]


def write_png_rgb8(path, width, height, pixels):
    raw = b"".join(b"\x00" + bytes(pixels[y * 3 * width:(y + 1) * 3 * width])
                   for y in range(height))

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8,
                                                                    2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def project(K, p):
    return (int(round(K["fx"] * p[0] / p[2] + K["cx"])),
            int(round(K["fy"] * p[1] / p[2] + K["cy"])))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("view")
    ap.add_argument("out")
    ap.add_argument("--fruitmesh", default="build/apps/fruitmesh/fruitmesh")
    args = ap.parse_args()
    truth = json.load(open(os.path.join(args.dataset, "poses.json")))[args.view]
    stem = os.path.splitext(os.path.basename(args.view))[0]
    mesh = os.path.join(args.dataset, truth["objects"][0]["mesh"])
    result = json.loads(subprocess.run(
        [args.fruitmesh, "register", "--template", mesh, "--scene",
         os.path.join(args.dataset, args.view), "--json"],
        capture_output=True, text=True, check=True).stdout)
    K = json.load(open(os.path.join(args.dataset, "depth", stem + ".json")))
    width, height, pixels = ev.read_png8(os.path.join(args.dataset, "rgb", stem + ".png"), 3)
    img = bytearray(pixels)  # drawn on in place
    vertices = ev.read_ply_vertices(mesh)
    centroid = result["template_model"]["centroid_m"]

    def put(u, v, colour, alpha):
        if 0 <= u < width and 0 <= v < height:
            i = 3 * (v * width + u)
            for c in range(3):
                img[i + c] = int((1 - alpha) * img[i + c] + alpha * colour[c])

    for o in result["objects"]:
        colour = COLOURS[min(o["pick_order"], len(COLOURS)) - 1]
        seen = set()
        for p in vertices:
            q = ev.apply(o["T_camera_model"], p)
            if q[2] > 0:
                seen.add(project(K, q))
        for u, v in seen:
            put(u, v, colour, 0.45)
        cu, cv = project(K, ev.apply(o["T_camera_model"], centroid))
        for k, ch in enumerate(str(o["pick_order"])):
            bits = DIGITS[int(ch)]
            for r in range(5):
                for c in range(3):
                    if bits[3 * r + c] == "1":
                        for dy in range(3):
                            for dx in range(3):
                                put(cu - 4 + 12 * k + 3 * c + dx, cv - 7 + 3 * r + dy,
                                    (255, 255, 255), 1.0)
    for obj in truth["objects"]:
        cu, cv = project(K, ev.apply(obj["T_camera_model"], centroid))
        for d in range(-3, 4):
            put(cu + d, cv + 10, (255, 255, 255), 1.0)
            put(cu, cv + 10 + d, (255, 255, 255), 1.0)
    # Crop to the pile with a margin and enlarge 2x (nearest pixel), so the fruit fill the image.
    us = [u for o in result["objects"] for u, _ in [project(K, ev.apply(o["T_camera_model"],
                                                                          centroid))]]
    vs = [v for o in result["objects"] for _, v in [project(K, ev.apply(o["T_camera_model"],
                                                                          centroid))]]
    margin = 70
    u0, u1 = max(0, min(us) - margin), min(width, max(us) + margin)
    v0, v1 = max(0, min(vs) - margin), min(height, max(vs) + margin)
    out_w, out_h = 2 * (u1 - u0), 2 * (v1 - v0)
    out = bytearray(3 * out_w * out_h)
    for y in range(out_h):
        for x in range(out_w):
            i = 3 * ((v0 + y // 2) * width + u0 + x // 2)
            out[3 * (y * out_w + x):3 * (y * out_w + x) + 3] = img[i:i + 3]
    write_png_rgb8(args.out, out_w, out_h, out)
    print("%s: %d objects drawn" % (args.out, len(result["objects"])))


if __name__ == "__main__":
    main()
