#!/usr/bin/env python3
"""Writes the fuzz targets' seed files into tests/fuzz/corpus/<target>/ (valid inputs of every
format and variant each reader knows, small enough for the fuzzer's 4 KiB inputs).

    scripts/fuzz_seeds.py [--fruitmesh BIN]

Clouds and meshes are meshes/box.ply converted by `fruitmesh convert` to every format and
encoding; PNGs (16-bit depth, 8- and 16-bit labels, RGB, RGBA, grey, palette) are written
here; intrinsics are tests/data/intrinsics' files; manifests are written here (quoted fields,
optional columns); tests/data/bad's refused files seed their readers' error paths.
scripts/run-fuzz.sh adds, beside them, every input that reached new code.
"""

import argparse
import os
import shutil
import struct
import subprocess
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def png(width, height, bit_depth, colour_type, rows, palette=None):
    """A PNG of the given rows (bytes per row, no filter byte), filter 0 on every row."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    raw = b"".join(b"\0" + row for row in rows)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth,
                                                           colour_type, 0, 0, 0))
    if palette is not None:
        out += chunk(b"PLTE", palette)
    return out + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def write(target, name, data):
    folder = os.path.join(CORPUS, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fruitmesh", default=os.path.join(ROOT, "build", "apps", "fruitmesh",
                                                            "fruitmesh"))
    args = parser.parse_args()
    box = os.path.join(ROOT, "meshes", "box.ply")

    def convert(target, name, *options):
        folder = os.path.join(CORPUS, target)
        os.makedirs(folder, exist_ok=True)
        subprocess.run([args.fruitmesh, "convert", box, *options, "--out",
                        os.path.join(folder, name)], check=True, capture_output=True)

    for enc in ("ascii", "binary", "binary-be"):
        convert("ply_mesh", f"box-{enc}.ply", "--as", "mesh", "--encoding", enc)
        convert("ply_cloud", f"box-{enc}.ply", "--as", "cloud", "--encoding", enc)
    for enc in ("ascii", "binary"):
        convert("pcd", f"box-{enc}.pcd", "--as", "cloud", "--encoding", enc)
        convert("stl", f"box-{enc}.stl", "--encoding", enc)
    convert("obj", "box.obj")
    convert("off", "box.off")
    convert("xyz", "box.xyz", "--as", "cloud")
    write("xyzn", "two.xyzn", "0 0 0 0 0 1\n1 0 0 0 0 1\n")
    write("xyz", "comma.xyz", "0,0,0\n0.1,0.2,0.3\n# comment\n1 2 3\n")

    w, h = 16, 12
    depth = [b"".join(struct.pack(">H", 0 if (x + y) % 7 == 0 else 300 + 10 * x + y)
                      for x in range(w)) for y in range(h)]
    write("depth_png", "ramp.png", png(w, h, 16, 0, depth))
    write("label_png", "labels8.png", png(w, h, 8, 0, [bytes((x // 4 + y // 6) % 3 for x in range(w))
                                                        for y in range(h)]))
    write("label_png", "labels16.png", png(w, h, 16, 0, [b"".join(struct.pack(">H", 1000 * (x // 8))
                                                                  for x in range(w)) for y in range(h)]))
    write("color_png", "rgb.png", png(w, h, 8, 2, [bytes(v for x in range(w) for v in (x * 16, y * 20, 128))
                                                   for y in range(h)]))
    write("color_png", "rgba.png", png(w, h, 8, 6, [bytes(v for x in range(w) for v in (x * 16, y * 20, 9, 255))
                                                    for y in range(h)]))
    write("color_png", "grey.png", png(w, h, 8, 0, [bytes(x * 16 for x in range(w)) for y in range(h)]))
    write("color_png", "palette.png", png(w, h, 8, 3, [bytes(x % 3 for x in range(w)) for y in range(h)],
                                          palette=bytes((255, 0, 0, 0, 255, 0, 0, 0, 255))))
    write("color_png", "rgb16.png", png(4, 3, 16, 2, [b"".join(struct.pack(">HHH", 4000 * x, 9000, 60000)
                                                               for x in range(4)) for y in range(3)]))

    intrinsics = os.path.join(ROOT, "tests", "data", "intrinsics")
    os.makedirs(os.path.join(CORPUS, "intrinsics"), exist_ok=True)
    for name in sorted(os.listdir(intrinsics)):
        if name.endswith((".json", ".yaml")):
            shutil.copy(os.path.join(intrinsics, name), os.path.join(CORPUS, "intrinsics", name))

    bad = os.path.join(ROOT, "tests", "data", "bad")
    prefixes = {"ply_": ("ply_cloud", "ply_mesh"), "pcd_": ("pcd",), "obj_": ("obj",),
                "off_": ("off",), "stl_": ("stl",), "depth_": ("depth_png",),
                "intrinsics_": ("intrinsics",), "xyz_": ("xyz",), "xyzn_": ("xyzn",)}
    for name in sorted(os.listdir(bad)):
        for prefix, targets in prefixes.items():
            if name.startswith(prefix):
                for target in targets:
                    shutil.copy(os.path.join(bad, name), os.path.join(CORPUS, target, "bad-" + name))

    write("manifest", "plain.csv", "file,mass_g,volume_cm3,fruit_id\na.ply,10.5,11,f1\nb.ply,9,,f2\n")
    write("manifest", "quoted.csv", 'file,mass_g\n"dir, with comma/a.ply",1e1\n"say ""x"".ply",3\r\n')
    write("manifest", "extra.csv", "height_m,file,mass_g,roll_deg\n0.3,c.pcd,20,15\n")
    write("template_cache", "tetrahedron.template", template_cache())
    write("template_cache", "tetrahedron-no-fpfh.template", template_cache(fpfh=False))


def template_cache(fpfh=True):
    """A template cache as lib/register/src/template_cache.cpp writes it, for a template of a
    few samples (a real one is hundreds of kilobytes): default TemplateParams, a 0.1 m
    diameter, four samples at a tetrahedron's corners, one rest. Without fpfh its params differ
    from the fuzz target's, so the reader refuses it as stale."""
    d = 0.1
    corners = [(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
    unit = [tuple(c / 3 ** 0.5 for c in p) for p in corners]
    points = [tuple(0.5 * d / 3 ** 0.5 * c for c in p) for p in corners]

    def vec_array(vectors):
        return struct.pack("<Q", len(vectors)) + b"".join(struct.pack("<3d", *v) for v in vectors)

    params = struct.pack("<4dQQqBB", 0.01, 0.04, 0.08, 5.0, 16, 1, 200, int(fpfh), 0)
    sizes = struct.pack("<4d", d, 0.01, 0.5 * d, -1.0)  # diameter, area, radius, no volume
    frame = struct.pack("<3d", 0, 0, 0) + struct.pack("<9d", 1, 0, 0, 0, 1, 0, 0, 0, 1)
    frame += struct.pack("<3d", d, d, d)
    features = struct.pack("<Q", len(points) if fpfh else 0)
    if fpfh:
        features += b"".join(struct.pack("<33f", *([100 / 11] * 33)) for _ in points)
    rests = vec_array([(0, 0, 1)]) + struct.pack("<Q", 1) + struct.pack("<d", 0.3 * d)
    return (b"FMTEMPL\n" + struct.pack("<IQ", 2, 0x5EED) + params + sizes + frame +
            vec_array(points) + vec_array(unit) + vec_array(points) + vec_array(unit) +
            features + rests)


if __name__ == "__main__":
    main()
