#!/usr/bin/env python3
"""A large test cloud: a table seen from above with a sphere's visible cap on it, written as a
binary little-endian PLY of float32 x, y, z in the camera frame (metres).

    /usr/bin/python3 scripts/big_cloud.py --points 10000000 --out /tmp/big/cloud.ply

The table is the plane z = 0.5 m in front of the camera, 1 m x 1 m, with 0.5 mm Gaussian depth
noise; the fruit a 20 mm sphere resting on it at the centre, sampled on the cap a camera above it
sees (a hundredth of the points). Seeded, so the same command writes the same file.
"""
import argparse

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=10_000_000)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    table_z, radius, sigma = 0.5, 0.02, 0.0005
    n_fruit = a.points // 100
    n_table = a.points - n_fruit
    drawn = n_table + n_table // 100  # more than enough: the table under the fruit is hidden
    table = np.empty((drawn, 3), np.float32)
    table[:, 0] = rng.uniform(-0.5, 0.5, drawn)
    table[:, 1] = rng.uniform(-0.5, 0.5, drawn)
    table[:, 2] = table_z + rng.normal(0, sigma, drawn)
    under = table[:, 0] ** 2 + table[:, 1] ** 2 < radius ** 2
    table = table[~under][:n_table]
    # The cap seen from the camera at the origin: directions on the upper hemisphere (toward
    # the camera, -z), the sphere's centre one radius above the table.
    d = rng.normal(size=(n_fruit, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    d[:, 2] = -np.abs(d[:, 2])
    fruit = (np.array([0, 0, table_z - radius]) + radius * d).astype(np.float32)
    fruit[:, 2] += rng.normal(0, sigma, n_fruit).astype(np.float32)
    points = np.concatenate([table, fruit])
    with open(a.out, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n" % len(points)).encode())
        f.write(points.astype("<f4").tobytes())
    print("%s: %d points" % (a.out, len(points)))


if __name__ == "__main__":
    main()
