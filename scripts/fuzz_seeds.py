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


if __name__ == "__main__":
    main()
