#!/usr/bin/env python3
"""Runs `fruitmesh audit` and `fruitmesh audit --repair` on a folder of real meshes (OFF, OBJ,
PLY, STL) and checks every property the audit reports against an independent check computed here
from the raw file: our own parsers (numpy), topology by vertex index with the audit's own
definitions (docs/audit.md, lib/core/src/mesh_topology.cpp), welding by bit-identical position,
an exact self-intersection test (rational arithmetic, shared corners by position do not cross),
exact signed volumes, and the volume a closed surface encloses by the parity rule (nested shells
found by winding number). Open3D 0.16 (when importable) is run as a peer; where its definitions
differ from the audit's the difference is explained, not counted.

    /usr/bin/python3 scripts/public_meshes_audit.py FOLDER [--sources FOLDER/SOURCES.csv]
        [--fruitmesh build/apps/fruitmesh/fruitmesh] [--timeout 300] [--keep DIR] [--json OUT]

Per file: `audit FILE --json`, `audit FILE --repair OUT.ply --json`, and `audit OUT.ply --json`;
each must exit 0, or 2 with one line "fruitmesh: error: ..." (a signal or a time-out is a
crash). Prints one row a file (. agrees, X disagrees, - not applicable), every disagreement in
words, the peer's differences, and a summary; exits 1 on any crash or disagreement.
"""
import argparse
import csv
import json
import math
import os
import re
import struct
import subprocess
import sys
import tempfile
from collections import Counter, defaultdict
from fractions import Fraction

import numpy as np

MESH_EXTENSIONS = (".off", ".obj", ".ply", ".stl")
CM3_PER_M3 = 1e6
TOPOLOGY_FIELDS = ("vertices", "faces", "closed", "manifold", "oriented", "components", "genus",
                   "boundary_edges", "non_manifold_edges", "non_manifold_vertices",
                   "misoriented_edges", "degenerate_faces", "unreferenced_vertices")


class ParseError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# Parsers: positions (n, 3) float64 and polygons (lists of vertex indices), as the files say.


def parse_off(data):
    rows = [line.split("#", 1)[0].split() for line in data.decode("latin-1").split("\n")]
    rows = [r for r in rows if r]
    if not rows or rows[0][0] not in ("OFF", "COFF", "NOFF", "CNOFF"):
        raise ParseError("no OFF magic")
    counts, first = (rows[0][1:], 1) if len(rows[0]) > 1 else (rows[1], 2)
    nv, nf = int(counts[0]), int(counts[1])
    if len(rows) < first + nv + nf:
        raise ParseError("OFF ends early")
    points = [[float(x) for x in r[:3]] for r in rows[first:first + nv]]
    polygons = []
    for r in rows[first + nv:first + nv + nf]:
        n = int(r[0])
        corners = [int(x) for x in r[1:1 + n]]
        if n < 3 or len(corners) < n or any(not 0 <= c < nv for c in corners):
            raise ParseError("bad OFF face")
        polygons.append(corners)
    return np.array(points, dtype=float).reshape(-1, 3), polygons


def parse_obj(data):
    # A backslash at the end of a line continues it (OBJ specification, "Line continuation").
    text = re.sub(r"\\\r?\n", " ", data.decode("latin-1"))
    points, polygons = [], []
    for line in text.split("\n"):
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        if words[0] == "v":
            points.append([float(x) for x in words[1:4]])
        elif words[0] == "f":
            corners = []
            for word in words[1:]:
                index = int(word.split("/")[0])
                corners.append(index - 1 if index > 0 else len(points) + index)
                if index == 0 or not 0 <= corners[-1] < len(points):
                    raise ParseError("OBJ face index out of range")
            if len(corners) < 3:
                raise ParseError("OBJ face with fewer than three corners")
            polygons.append(corners)
    return np.array(points, dtype=float).reshape(-1, 3), polygons


PLY_TYPES = {"char": "b", "int8": "b", "uchar": "B", "uint8": "B", "short": "h", "int16": "h",
             "ushort": "H", "uint16": "H", "int": "i", "int32": "i", "uint": "I", "uint32": "I",
             "float": "f", "float32": "f", "double": "d", "float64": "d"}


def parse_ply(data):
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise ParseError("no PLY header")
    body_start = data.index(b"\n", end) + 1
    encoding, elements = None, []
    for line in data[:end].decode("latin-1").split("\n"):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info", "ply"):
            continue
        if words[0] == "format":
            encoding = words[1]
        elif words[0] == "element":
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property":
            prop = (words[4], PLY_TYPES[words[2]], PLY_TYPES[words[3]]) if words[1] == "list" \
                else (words[2], None, PLY_TYPES[words[1]])
            elements[-1][2].append(prop)
    if encoding == "ascii":
        tokens = iter(data[body_start:].split())

        def take(kind):
            word = next(tokens)
            return float(word) if kind in "fd" else int(word)
    else:
        order = "<" if encoding == "binary_little_endian" else ">"
        offset = [body_start]

        def take(kind):
            value = struct.unpack_from(order + kind, data, offset[0])[0]
            offset[0] += struct.calcsize(kind)
            return value
    points, polygons = [], []
    for name, count, props in elements:
        for _ in range(count):
            record = {}
            for prop_name, count_kind, kind in props:
                if count_kind is None:
                    record[prop_name] = take(kind)
                else:
                    record[prop_name] = [take(kind) for _ in range(int(take(count_kind)))]
            if name == "vertex":
                points.append([record["x"], record["y"], record["z"]])
            elif name == "face":
                corners = record.get("vertex_indices", record.get("vertex_index"))
                polygons.append([int(c) for c in corners])
    if any(not 0 <= c < len(points) for p in polygons for c in p):
        raise ParseError("PLY face index out of range")
    return np.array(points, dtype=float).reshape(-1, 3), polygons


def parse_stl(data):
    count = struct.unpack_from("<I", data, 80)[0] if len(data) >= 84 else -1
    if len(data) == 84 + 50 * count:
        triples = [struct.unpack_from("<9f", data, 84 + 50 * i + 12) for i in range(count)]
        points = np.array(triples, dtype=np.float32).astype(float).reshape(-1, 3)
    else:
        words = data.decode("latin-1").split()
        if not words or words[0] != "solid" or "endsolid" not in words:
            raise ParseError("not an STL file")
        values = [float(words[i + k]) for i, w in enumerate(words) if w == "vertex"
                  for k in (1, 2, 3)]
        points = np.array(values, dtype=float).reshape(-1, 3)
    if len(points) % 3:
        raise ParseError("STL facet without three vertices")
    return points, [[i, i + 1, i + 2] for i in range(0, len(points), 3)]


def load(path):
    """The mesh as fruitmesh should see it: fan-triangulated polygons, vertices with non-finite
    coordinates dropped with every face that uses them, STL corners welded by position."""
    with open(path, "rb") as f:
        data = f.read()
    ext = os.path.splitext(path)[1].lower()
    parse = {".off": parse_off, ".obj": parse_obj, ".ply": parse_ply, ".stl": parse_stl}[ext]
    try:
        points, polygons = parse(data)
    except (ValueError, KeyError, IndexError, TypeError, StopIteration, struct.error) as e:
        raise ParseError(f"{type(e).__name__}: {e}") from e
    finite = np.isfinite(points).all(axis=1)
    new_index = np.cumsum(finite) - 1
    faces, triangulated = [], 0
    for p in polygons:
        if len(p) < 3 or not all(finite[c] for c in p):
            continue
        triangulated += len(p) > 3
        faces += [[new_index[p[0]], new_index[p[k]], new_index[p[k + 1]]]
                  for k in range(1, len(p) - 1)]
    vertices = points[finite]
    faces = np.array(faces, dtype=np.int64).reshape(-1, 3)
    if ext == ".stl":
        vertices, faces, _ = weld(vertices, faces)
    if len(faces) == 0:
        raise ParseError("no faces")
    return {"V": vertices, "F": faces, "polygons_triangulated": triangulated,
            "dropped_nonfinite": int((~finite).sum())}


def weld(vertices, faces):
    """Vertices at bit-identical positions (-0 is 0) merged into the first; faces kept."""
    keys = np.ascontiguousarray(vertices + 0.0).view(np.uint64).reshape(-1, 3)
    first, remap, kept = {}, np.empty(len(vertices), dtype=np.int64), []
    for i, key in enumerate(map(tuple, keys)):
        if key not in first:
            first[key] = len(kept)
            kept.append(i)
        remap[i] = first[key]
    return vertices[kept].reshape(-1, 3), remap[faces], len(vertices) - len(kept)


# ---------------------------------------------------------------------------------------------
# Topology by vertex index, with the audit's definitions.


class Sets:
    def __init__(self, n):
        self.parent = list(range(n))

    def find(self, x):
        root = x
        while self.parent[root] != root:
            root = self.parent[root]
        while self.parent[x] != root:
            self.parent[x], x = root, self.parent[x]
        return root

    def unite(self, a, b):
        a, b = self.find(a), self.find(b)
        if a != b:
            self.parent[max(a, b)] = min(a, b)


def degenerate_mask(faces):
    a, b, c = faces[:, 0], faces[:, 1], faces[:, 2]
    return (a == b) | (b == c) | (a == c)


def topology(vertices, faces):
    nv = len(vertices)
    degenerate = degenerate_mask(faces)
    good = faces[~degenerate]
    directed = np.concatenate([good[:, [0, 1]], good[:, [1, 2]], good[:, [2, 0]]])
    key = directed.min(axis=1) * max(nv, 1) + directed.max(axis=1)
    edges, inverse, uses = np.unique(key, return_inverse=True, return_counts=True)
    forward = np.bincount(inverse, weights=directed[:, 0] < directed[:, 1], minlength=len(edges))
    # A vertex's faces form one fan when its link graph (one edge a face: the two other corners)
    # is connected.
    links = defaultdict(list)
    for a, b, c in good.tolist():
        links[a].append((b, c))
        links[b].append((c, a))
        links[c].append((a, b))
    non_manifold_vertices = 0
    for pairs in links.values():
        nodes = {u: i for i, u in enumerate({u for pair in pairs for u in pair})}
        fans = Sets(len(nodes))
        for u, w in pairs:
            fans.unite(nodes[u], nodes[w])
        non_manifold_vertices += len({fans.find(i) for i in range(len(nodes))}) > 1
    # Components: vertices joined through the faces that use them (degenerate faces too),
    # counted where they hold a vertex of a non-degenerate face.
    joined = Sets(nv)
    for a, b, c in faces.tolist():
        joined.unite(a, b)
        joined.unite(b, c)
    used = np.unique(good)
    root_of = {v: joined.find(v) for v in used.tolist()}
    components = len(set(root_of.values()))
    boundary = int((uses == 1).sum())
    closed = len(good) > 0 and boundary == 0
    manifold = bool(len(good) > 0 and (uses > 2).sum() == 0 and non_manifold_vertices == 0
                    and degenerate.sum() == 0)
    misoriented = int(((uses == 2) & ((forward == 0) | (forward == 2))).sum())
    oriented = manifold and misoriented == 0
    genus = None
    if closed and oriented:
        # Each component's own Euler characteristic: g = (2 - chi) / 2, summed.
        chi = Counter()
        for v, r in root_of.items():
            chi[r] += 1
        edge_ends = edges // max(nv, 1)
        for e in edge_ends.tolist():
            chi[root_of[e]] -= 1
        for f in good[:, 0].tolist():
            chi[root_of[f]] += 1
        genus = sum((2 - x) // 2 for x in chi.values())
    return {"vertices": nv, "faces": len(faces), "closed": bool(closed), "manifold": manifold,
            "oriented": bool(oriented), "components": components, "genus": genus,
            "boundary_edges": boundary, "non_manifold_edges": int((uses > 2).sum()),
            "non_manifold_vertices": non_manifold_vertices, "misoriented_edges": misoriented,
            "degenerate_faces": int(degenerate.sum()), "unreferenced_vertices": nv - len(used),
            "_root_of": root_of, "_boundary_key": edges[uses == 1]}


def hole_count(topo, nv):
    """Boundary loops, as connected pieces of the graph of boundary edges."""
    keys = topo["_boundary_key"].tolist()
    if not keys:
        return 0
    ends = [(k // max(nv, 1), k % max(nv, 1)) for k in keys]
    ids = {v: i for i, v in enumerate({v for e in ends for v in e})}
    loops = Sets(len(ids))
    for a, b in ends:
        loops.unite(ids[a], ids[b])
    return len({loops.find(i) for i in range(len(ids))})


# ---------------------------------------------------------------------------------------------
# Self-intersection by position, exact: faces repeating a position are left out, a face of zero
# area or two faces on the same three positions cross, faces meeting only at shared corners do
# not.

ORIENT3D_BOUND = 7.771561172376103e-16  # Shewchuk's a-priori error bound for orient3d
ORIENT2D_BOUND = 3.330669073875473e-16


def orient3d(a, b, c, d):
    ax, ay, az = a[0] - d[0], a[1] - d[1], a[2] - d[2]
    bx, by, bz = b[0] - d[0], b[1] - d[1], b[2] - d[2]
    cx, cy, cz = c[0] - d[0], c[1] - d[1], c[2] - d[2]
    det = ax * (by * cz - bz * cy) + bx * (cy * az - cz * ay) + cx * (ay * bz - az * by)
    bound = (abs(ax) * (abs(by * cz) + abs(bz * cy)) + abs(bx) * (abs(cy * az) + abs(cz * ay))
             + abs(cx) * (abs(ay * bz) + abs(az * by))) * ORIENT3D_BOUND
    if abs(det) > bound:
        return 1 if det > 0 else -1
    a, b, c, d = ([Fraction(x) for x in p] for p in (a, b, c, d))
    ax, ay, az = a[0] - d[0], a[1] - d[1], a[2] - d[2]
    bx, by, bz = b[0] - d[0], b[1] - d[1], b[2] - d[2]
    cx, cy, cz = c[0] - d[0], c[1] - d[1], c[2] - d[2]
    det = ax * (by * cz - bz * cy) + bx * (cy * az - cz * ay) + cx * (ay * bz - az * by)
    return (det > 0) - (det < 0)


def orient2d(a, b, c):
    det = (a[0] - c[0]) * (b[1] - c[1]) - (a[1] - c[1]) * (b[0] - c[0])
    bound = (abs((a[0] - c[0]) * (b[1] - c[1])) + abs((a[1] - c[1]) * (b[0] - c[0])))
    bound *= ORIENT2D_BOUND
    if abs(det) > bound:
        return 1 if det > 0 else -1
    a, b, c = ([Fraction(x) for x in p] for p in (a, b, c))
    det = (a[0] - c[0]) * (b[1] - c[1]) - (a[1] - c[1]) * (b[0] - c[0])
    return (det > 0) - (det < 0)


def drop_axis(p, q, r):
    n = np.cross(np.subtract(q, p), np.subtract(r, p))
    return int(np.argmax(np.abs(n)))


def flat(point, axis):
    return tuple(point[k] for k in range(3) if k != axis)


def segments_meet_2d(a, b, c, d):
    o1, o2, o3, o4 = orient2d(a, b, c), orient2d(a, b, d), orient2d(c, d, a), orient2d(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True

    def within(p, q, x):  # x on the line pq: is it within the segment?
        return all(min(p[k], q[k]) <= x[k] <= max(p[k], q[k]) for k in range(2))
    return ((o1 == 0 and within(a, b, c)) or (o2 == 0 and within(a, b, d))
            or (o3 == 0 and within(c, d, a)) or (o4 == 0 and within(c, d, b)))


def point_in_triangle_2d(x, p, q, r):
    s = (orient2d(p, q, x), orient2d(q, r, x), orient2d(r, p, x))
    return all(v >= 0 for v in s) or all(v <= 0 for v in s)


def segment_meets_triangle(a, b, p, q, r):
    oa, ob = orient3d(p, q, r, a), orient3d(p, q, r, b)
    if oa * ob > 0:
        return False
    if oa == 0 and ob == 0:  # coplanar: in the plane, projected along the normal's largest axis
        k = drop_axis(p, q, r)
        a2, b2, p2, q2, r2 = (flat(x, k) for x in (a, b, p, q, r))
        return (point_in_triangle_2d(a2, p2, q2, r2) or point_in_triangle_2d(b2, p2, q2, r2)
                or any(segments_meet_2d(a2, b2, u, w) for u, w in ((p2, q2), (q2, r2), (r2, p2))))
    s = (orient3d(a, b, p, q), orient3d(a, b, q, r), orient3d(a, b, r, p))
    return all(v >= 0 for v in s) or all(v <= 0 for v in s)


def triangles_cross(ta, tb, P):
    """Whether triangles ta, tb (vertex ids of welded positions P) meet other than at corners
    they share."""
    shared = set(ta) & set(tb)
    A, B = [P[i] for i in ta], [P[i] for i in tb]
    if len(shared) == 3:
        return True
    if len(shared) == 2:
        p, q = (P[i] for i in shared)
        r = P[next(i for i in ta if i not in shared)]
        s = P[next(i for i in tb if i not in shared)]
        if orient3d(p, q, r, s) != 0:
            return False
        k = drop_axis(p, q, r)
        return orient2d(flat(p, k), flat(q, k), flat(r, k)) * orient2d(flat(p, k), flat(q, k),
                                                                      flat(s, k)) > 0
    if len(shared) == 1:
        a1, a2 = (P[i] for i in ta if i not in shared)
        b1, b2 = (P[i] for i in tb if i not in shared)
        return segment_meets_triangle(a1, a2, *B) or segment_meets_triangle(b1, b2, *A)
    return (any(segment_meets_triangle(A[i], A[(i + 1) % 3], *B) for i in range(3))
            or any(segment_meets_triangle(B[i], B[(i + 1) % 3], *A) for i in range(3)))


def self_intersects(vertices, faces, max_faces):
    """True, False, or None when the mesh has more faces than max_faces (not checked)."""
    positions, welded, _ = weld(vertices, faces)
    welded = welded[~degenerate_mask(welded)]
    if len(np.unique(np.sort(welded, axis=1), axis=0)) < len(welded):
        return True  # two faces on the same three positions
    if len(welded) > max_faces:
        return None
    P = [tuple(p) for p in positions.tolist()]
    tris = welded.tolist()
    for a, b, c in tris:
        if all(orient2d(flat(P[a], k), flat(P[b], k), flat(P[c], k)) == 0 for k in range(3)):
            return True  # zero area: three distinct positions on one line
    corners = positions[welded]
    low, high = corners.min(axis=1), corners.max(axis=1)
    order = np.argsort(low[:, 0], kind="stable")
    for n, i in enumerate(order.tolist()):  # sweep along x, then test the boxes
        rest = order[n + 1:]
        rest = rest[low[rest, 0] <= high[i, 0]]
        rest = rest[((low[rest] <= high[i]) & (high[rest] >= low[i])).all(axis=1)]
        for j in rest.tolist():
            if triangles_cross(tris[i], tris[j], P):
                return True
    return False


# ---------------------------------------------------------------------------------------------
# Volumes.


def exact_signed_volume(vertices, faces):
    exact = [[Fraction(x) for x in p] for p in vertices.tolist()]
    total = Fraction(0)
    for a, b, c in faces.tolist():
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = exact[a], exact[b], exact[c]
        total += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
    return total / 6


def winding_number(point, tris):
    """Generalised winding number of closed triangles (k, 3, 3) around point (van Oosterom and
    Strackee's solid angle)."""
    a, b, c = (tris[:, k] - point for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la
           + np.einsum("ij,ij->i", c, a) * lb)
    return np.arctan2(det, den).sum() / (2 * math.pi)


def enclosed_volumes(vertices, faces, topo):
    """For a closed mesh: the volume inside by the parity rule (shells nested by winding number,
    a shell at even depth adds its volume, at odd depth removes it), and the volume inside the
    outermost shells (what filling every bounded region gives, cavities included)."""
    good = faces[~degenerate_mask(faces)]
    root_of = topo["_root_of"]
    by_component = defaultdict(list)
    for f in good.tolist():
        by_component[root_of[f[0]]].append(f)
    shells = {r: np.array(fs) for r, fs in by_component.items()}
    volume = {r: abs(float(exact_signed_volume(vertices, fs))) for r, fs in shells.items()}
    depth = {}
    for r, fs in shells.items():
        depth[r] = 0
        for k, other in shells.items():
            if k == r:
                continue
            theirs = set(other.ravel().tolist())
            away = [f for f in fs.tolist() if not set(f) & theirs] or fs.tolist()
            probe = vertices[away[0]].mean(axis=0)
            depth[r] += abs(winding_number(probe, vertices[other])) > 0.5
    parity = sum(v * (-1) ** depth[r] for r, v in volume.items())
    outer = sum(v for r, v in volume.items() if depth[r] == 0)
    return parity, outer


# ---------------------------------------------------------------------------------------------
# Running fruitmesh.


def run(command, timeout):
    try:
        p = subprocess.run(command, capture_output=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"rc": None, "status": "hang", "json": None, "stderr": ""}
    stderr = p.stderr.decode(errors="replace")
    result = {"rc": p.returncode, "stderr": stderr.strip(), "json": None}
    if p.returncode < 0:
        result["status"] = "signal %d" % -p.returncode
    elif p.returncode == 0:
        try:
            result["json"] = json.loads(p.stdout)
            result["status"] = "ok"
        except ValueError:
            result["status"] = "exit 0 without JSON"
    elif p.returncode == 2:
        one_line = len(stderr.strip().split("\n")) == 1 and stderr.startswith("fruitmesh: error:")
        result["status"] = "refused" if one_line else "exit 2 without a one-line message"
    else:
        result["status"] = "exit %d" % p.returncode
    return result


def clean_exit(r):
    return r["status"] in ("ok", "refused")


# ---------------------------------------------------------------------------------------------
# Open3D as a peer, in a child process so that a crash in it cannot end this script.


def open3d_peer(npz):
    """The --peer mode: Open3D's answers for the mesh in npz, as one JSON line."""
    import open3d as o3d
    data = np.load(npz)
    m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(data["V"]),
                                  o3d.utility.Vector3iVector(data["F"].astype(np.int32)))
    out = {"edge_manifold": m.is_edge_manifold(allow_boundary_edges=True),
           "vertex_manifold": m.is_vertex_manifold(), "watertight": m.is_watertight(),
           "orientable": m.is_orientable(), "self_intersecting": m.is_self_intersecting()}
    out["clusters"] = len(np.asarray(m.cluster_connected_triangles()[1]))
    out["volume"] = m.get_volume() if out["watertight"] and out["orientable"] else None
    print(json.dumps(out))


def peer(vertices, faces, workdir, timeout):
    """Open3D in a process of its own, so that a crash or a hang in it cannot stop this one."""
    npz = os.path.join(workdir, "peer.npz")
    np.savez(npz, V=vertices, F=faces)
    try:
        p = subprocess.run([sys.executable, os.path.abspath(__file__), "--peer", npz],
                           capture_output=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": "open3d ran past the time-out"}
    if p.returncode != 0:
        last = (p.stderr.decode(errors="replace").strip().split("\n") or [""])[-1]
        return {"error": f"open3d exit {p.returncode}: {last}"}
    return json.loads(p.stdout)


# ---------------------------------------------------------------------------------------------
# Comparing.


def close(a, b, rel):
    return a is not None and b is not None and abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def compare_topology(reported, independent, fields=TOPOLOGY_FIELDS):
    return [f"{k} {reported.get(k)} vs {independent[k]}" for k in fields
            if reported.get(k) != independent[k]]


def check_file(path, args, workdir):
    """Runs the three commands on one file and fills its checks; defects name what the file
    holds: degenerate (a face repeating a vertex index), repeated (faces on the same three
    vertices as an earlier face), fused (vertices at the position of an earlier one), collapsed
    (faces degenerate once fused vertices are welded), nm-edges, nm-vertices, misoriented, holes
    (pieces of the boundary-edge graph), components, self-intersecting."""
    name = os.path.basename(path)
    checks, notes, defects = {}, [], []

    def put(key, ok, detail=""):
        checks[key] = ("." if ok else "X", detail)

    audit = run([args.fruitmesh, "audit", path, "--json"], args.timeout)
    out = os.path.join(workdir, name + ".repaired.ply")
    repair = run([args.fruitmesh, "audit", path, "--repair", out, "--json"], args.timeout)
    put("exit", clean_exit(audit) and clean_exit(repair),
        f"audit {audit['status']}, repair {repair['status']}")
    try:
        mesh = load(path)
    except ParseError as e:
        mesh, why = None, str(e)
    accepted = audit["status"] == "ok"
    put("parse", accepted == (mesh is not None),
        "fruitmesh: " + (audit["stderr"] or audit["status"]) if not accepted
        else "independent parser: " + why if mesh is None else "")
    result = {"file": name, "audit": audit["status"], "repair": repair["status"],
              "checks": checks, "notes": notes, "defects": defects, "peer": {}}
    if not accepted:
        notes.append("refused: " + (audit["stderr"] or audit["status"]))
    if mesh is None:
        return result
    V, F = mesh["V"], mesh["F"]
    topo = topology(V, F)
    _, welded_faces, fused = weld(V, F)
    welded_topo = topology(weld(V, F)[0], welded_faces)
    crossing = self_intersects(V, F, args.max_faces)

    # What the file holds, found independently.
    by_index = np.sort(F[~degenerate_mask(F)], axis=1)
    repeated = len(by_index) - len(np.unique(by_index, axis=0)) if len(by_index) else 0
    collapsed = welded_topo["degenerate_faces"] - topo["degenerate_faces"]
    for label, value in (("degenerate", topo["degenerate_faces"]), ("repeated", repeated),
                         ("fused", fused), ("collapsed", collapsed),
                         ("nm-edges", topo["non_manifold_edges"]),
                         ("nm-vertices", topo["non_manifold_vertices"]),
                         ("misoriented", topo["misoriented_edges"]),
                         ("holes", hole_count(topo, len(V))),
                         ("components", topo["components"] if topo["components"] > 1 else 0)):
        if value:
            defects.append(f"{label} {value}")
    if crossing:
        defects.append("self-intersecting")
    if not accepted:
        return result
    a = audit["json"]

    put("counts", all(a[k] == mesh[k] for k in ("polygons_triangulated", "dropped_nonfinite"))
        and (a["vertices"], a["faces"]) == (topo["vertices"], topo["faces"]),
        f"reported {a['vertices']} v {a['faces']} f, independent {topo['vertices']} v "
        f"{topo['faces']} f")
    for key in ("closed", "manifold", "oriented", "components", "genus", "boundary_edges",
                "non_manifold_edges", "non_manifold_vertices", "misoriented_edges",
                "degenerate_faces", "unreferenced_vertices"):
        put(key, a[key] == topo[key], f"reported {a[key]}, independent {topo[key]}")
    put("coincident_vertices", a["coincident_vertices"] == fused,
        f"reported {a['coincident_vertices']}, independent {fused}")
    diff = compare_topology(a["welded"], welded_topo)
    put("welded", not diff, "; ".join(diff))
    if crossing is None:
        checks["self_intersecting"] = ("-", f"over {args.max_faces} faces: not checked")
    else:
        put("self_intersecting", a["self_intersecting"] == crossing,
            f"reported {a['self_intersecting']}, independent {crossing}")

    # Volumes (m^3 here, cm^3 in the report).
    v = {k: (None if x is None else x / CM3_PER_M3) for k, x in a["volume_cm3"].items()}
    if topo["closed"]:
        exact = float(exact_signed_volume(V, F))
        put("exact", close(v["exact"], exact, 1e-12), f"reported {v['exact']}, exact {exact}")
    else:
        put("exact", v["exact"] is None, "a figure for an open mesh")
    if crossing is None:
        for key in ("rays", "tetgen"):
            checks[key] = ("-", "self-intersection not checked here")
    elif topo["closed"] and not crossing:
        parity, outer = enclosed_volumes(V, F, topo)
        resolution = a["rays"]["resolution"]
        if a["rays"]["odd_rays"]:
            checks["rays"] = ("-", f"{a['rays']['odd_rays']} odd rays: the audit marks it")
        else:
            put("rays", close(v["rays"], parity, 4.0 / resolution),
                f"rays {v['rays']}, parity volume {parity}")
        if v["tetgen"] is None:
            reason = a["volume_unavailable"].get("tetgen", "")
            put("tetgen", "abort" in reason or "time" in reason, "no figure: " + reason)
        else:
            detail = f"tetgen {v['tetgen']}, parity volume {parity}"
            if close(v["tetgen"], outer, 1e-9) and not close(outer, parity, 1e-9):
                detail += f" (= {outer}, the volume inside the outer shells: cavity filled)"
            put("tetgen", close(v["tetgen"], parity, 1e-9), detail)
    else:
        checks["rays"] = ("-", "open or self-intersecting: no one volume to compare")
        put("tetgen", v["tetgen"] is None, "a TetGen figure for an open or crossing surface")
    figures = [x for x in (v["exact"], v["tetgen"], v["rays"]) if x is not None]
    if len(figures) >= 2:
        reference = abs(v["exact"]) if v["exact"] is not None else max(map(abs, figures[:2]))
        spread = max(figures) - min(figures)
        expected = spread / reference if reference > 0 else None
        got = a["volume_max_rel_disagreement"]
        put("disagreement", (got is None and expected is None) or close(got, expected, 1e-6),
            f"reported {got}, from the figures {expected}")

    # The repair: what it says of its result, the audit of the result, and our own look at it.
    if repair["status"] == "ok":
        r = repair["json"]["repair"]
        claimed = r["result"]
        try:
            fixed = load(out)
        except ParseError as e:
            put("repair_result", False, f"{out} unreadable: {e}")
            return result
        fixed_topo = topology(fixed["V"], fixed["F"])
        again = run([args.fruitmesh, "audit", out, "--json"], args.timeout)
        result["again"] = again["status"]
        if not clean_exit(again):
            put("exit", False, f"audit of OUT {again['status']}")
        diff = compare_topology(claimed, fixed_topo)
        if again["status"] == "ok":
            diff += ["audit of OUT: " + d for d in compare_topology(again["json"], fixed_topo)]
        else:
            diff.append("audit of OUT: " + again["status"])
        put("repair_result", not diff, "; ".join(diff))
        fixed_crossing = self_intersects(fixed["V"], fixed["F"], args.max_faces)
        put("repair_holes", r["holes_left"] > 0 or fixed_topo["boundary_edges"] == 0,
            f"holes_left 0 but the result has {fixed_topo['boundary_edges']} boundary edges "
            f"in {hole_count(fixed_topo, len(fixed['V']))} loops")
        if claimed["closed"] and fixed_crossing is not None:
            seen = again["json"]["self_intersecting"] if again["status"] == "ok" else None
            put("repair_crossings", r["self_intersections_left"] == fixed_crossing,
                f"self_intersections_left {r['self_intersections_left']}, independent "
                f"{fixed_crossing}, audit of OUT {seen}")
        else:
            checks["repair_crossings"] = ("-", "result open: the repair does not look")
            if fixed_crossing:
                notes.append("repaired mesh is open and self-intersecting while "
                             "self_intersections_left is false (only closed results are looked at)")
        kinds = ",".join(f"{c['kind']} {c['count']}" for c in r["changes"]) or "none"
        result["repair_summary"] = (
            f"{kinds}; result closed {fixed_topo['closed']} manifold {fixed_topo['manifold']} "
            f"oriented {fixed_topo['oriented']}, self-intersecting {fixed_crossing}")
        result["repair_state"] = (fixed_topo["closed"], fixed_topo["manifold"],
                                  fixed_topo["oriented"], fixed_crossing)
    elif repair["status"] == "refused":
        notes.append("repair refused: " + repair["stderr"])

    result["peer"] = compare_peer(peer(V, F, workdir, args.timeout), a, topo)
    return result


def compare_peer(o, a, topo):
    """Open3D against the audit: '=' agrees, '~' differs where the definitions differ (said
    why), 'X' differs where they are the same."""
    if "error" in o:
        return {"open3d": ("-", o["error"])}
    degenerate = topo["degenerate_faces"] > 0
    why_degenerate = "Open3D counts the edges of degenerate faces"
    rows = {}

    def row(key, same, definitions_differ, why):
        rows[key] = ("=", "") if same else ("~", why) if definitions_differ else ("X", why)

    row("edge_manifold", o["edge_manifold"] == (a["non_manifold_edges"] == 0), degenerate,
        why_degenerate)
    row("vertex_manifold", o["vertex_manifold"] == (a["non_manifold_vertices"] == 0), degenerate,
        why_degenerate)
    row("orientable", o["orientable"] or not a["oriented"], False,
        "oriented faces, yet Open3D finds no orientation")
    row("clusters", o["clusters"] == a["components"], o["clusters"] >= a["components"],
        "Open3D joins faces through edges, the audit through vertices (a pinch is one component)")
    row("self_intersecting", o["self_intersecting"] == a["self_intersecting"], True,
        "Open3D skips pairs sharing a vertex index and keeps coincident vertices apart")
    watertight = a["closed"] and a["manifold"] and not a["self_intersecting"]
    row("watertight", o["watertight"] == watertight, True,
        "Open3D's watertight includes its own self-intersection test")
    if o["volume"] is not None and a["volume_cm3"]["exact"] is not None:
        exact = abs(a["volume_cm3"]["exact"]) / CM3_PER_M3
        row("volume", close(o["volume"], exact, 1e-9), False,
            f"Open3D {o['volume']}, exact {exact}")
    return rows


# ---------------------------------------------------------------------------------------------


COLUMNS = ("exit", "parse", "counts", "closed", "manifold", "oriented", "components", "genus",
           "boundary_edges", "non_manifold_edges", "non_manifold_vertices", "misoriented_edges",
           "degenerate_faces", "unreferenced_vertices", "coincident_vertices", "welded",
           "self_intersecting", "exact", "tetgen", "rays", "disagreement", "repair_result",
           "repair_holes", "repair_crossings")
SHORT = ("ex", "pa", "n", "cl", "mf", "or", "cc", "g", "be", "ne", "nv", "mo", "dg", "ur", "cv",
         "wd", "si", "vx", "vt", "vr", "vd", "rr", "rh", "rc")


def sources_by_file(path):
    if not path or not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        return {row["file"]: row for row in csv.DictReader(f)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", nargs="?")
    parser.add_argument("--peer", help=argparse.SUPPRESS)
    parser.add_argument("--sources", help="CSV with columns file,repo,path,commit")
    parser.add_argument("--fruitmesh", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "build", "apps", "fruitmesh",
        "fruitmesh"))
    parser.add_argument("--timeout", type=float, default=300, help="seconds a command may run")
    parser.add_argument("--max-faces", type=int, default=20000,
                        help="largest mesh whose self-intersection is checked here")
    parser.add_argument("--keep", help="write the repaired meshes here (default: a scratch folder)")
    parser.add_argument("--json", help="write every result here")
    args = parser.parse_args()
    if args.peer:
        return open3d_peer(args.peer)
    if not args.folder:
        parser.error("FOLDER is required")
    sources = sources_by_file(args.sources or os.path.join(args.folder, "SOURCES.csv"))
    files = sorted(f for f in os.listdir(args.folder) if f.lower().endswith(MESH_EXTENSIONS))
    with tempfile.TemporaryDirectory() as scratch:
        workdir = args.keep or scratch
        os.makedirs(workdir, exist_ok=True)
        results = [check_file(os.path.join(args.folder, f), args, workdir) for f in files]

    print("Legend: . agrees, X disagrees, - not applicable. Columns: "
          + ", ".join(f"{s}={c}" for s, c in zip(SHORT, COLUMNS)))
    print(f"{'#':>2} {'file':<34} {' '.join(f'{s:>2}' for s in SHORT)}  defects")
    for i, r in enumerate(results, 1):
        src = sources.get(r["file"])
        label = os.path.basename(src["path"]) if src else r["file"]
        cells = " ".join(f"{r['checks'].get(c, ('-', ''))[0]:>2}" for c in COLUMNS)
        print(f"{i:>2} {label[:34]:<34} {cells}  {', '.join(r['defects']) or '-'}")
    print("\nDisagreements:")
    total = Counter()
    agreed = Counter()
    for i, r in enumerate(results, 1):
        for c in COLUMNS:
            mark, detail = r["checks"].get(c, ("-", ""))
            if mark != "-":
                total[c] += 1
                agreed[c] += mark == "."
            if mark == "X":
                print(f"  #{i} {r['file']}: {c}: {detail}")
    print("\nNotes:")
    for i, r in enumerate(results, 1):
        for n in r["notes"]:
            print(f"  #{i} {r['file']}: {n}")
        if "repair_summary" in r:
            print(f"  #{i} repair: {r['repair_summary']}")
    print("\nOpen3D as a peer (= agrees, ~ differs where its definition differs, X differs):")
    peer_rows = Counter()
    for i, r in enumerate(results, 1):
        for k, (mark, why) in r["peer"].items():
            peer_rows[(k, mark)] += 1
            if mark != "=":
                print(f"  #{i} {k} {mark} {why}")

    runs = [s for r in results for s in (r["audit"], r["repair"], r.get("again")) if s]
    exits = Counter(runs)
    crashes = sum(1 for s in runs if s not in ("ok", "refused"))
    disagreements = sum(total[c] - agreed[c] for c in COLUMNS)
    repaired = [r["repair_state"] for r in results if "repair_state" in r]
    print("\nPer property, agreed/checked: "
          + ", ".join(f"{c} {agreed[c]}/{total[c]}" for c in COLUMNS if total[c]))
    print("Open3D peer: " + ", ".join(f"{k} {m} {n}" for (k, m), n in sorted(peer_rows.items())))
    print(f"Summary: {len(results)} files, {len(runs)} runs: "
          + ", ".join(f"{k} {n}" for k, n in sorted(exits.items()))
          + f"; {crashes} crashes or hangs; {disagreements} disagreements in "
          f"{sum(total.values())} checks; repair wrote {len(repaired)} meshes: "
          f"{sum(s[0] for s in repaired)} closed, {sum(s[1] for s in repaired)} manifold, "
          f"{sum(s[2] for s in repaired)} oriented, "
          f"{sum(1 for s in repaired if s[0] and s[1] and s[2] and s[3] is False)} closed "
          "oriented manifolds free of crossings")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1, default=str)
    sys.exit(1 if crashes or disagreements else 0)


if __name__ == "__main__":
    main()
