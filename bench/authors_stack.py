#!/usr/bin/env python3
"""The authors' kind of stack on the same scan as bench_pipeline, per stage (docs/benchmarks.md).

numpy voxel grid (centroid per 0.3 mm voxel), scikit-learn DBSCAN on the points above each
reference plane, the Appendix A Delaunay edge-deletion concave hull (scipy's Delaunay, the
deletion loop in Python as in the authors' notebook), shapely for the deposition region and the
zigzag lines clipped to it. Prints one JSON object of median CPU times in milliseconds (process
time: under other load, wall times say more about the load than about the code).
Units: the scan is x y z in metres; all parameters are metres.
"""
import argparse
import heapq
import json
import statistics
import time

import numpy as np
from scipy.spatial import Delaunay
from shapely.geometry import LineString, Polygon, box
from shapely.ops import unary_union
from sklearn.cluster import DBSCAN


def voxel_grid(xyz, leaf):
    keys = np.floor(xyz / leaf).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    out = np.empty((counts.size, 3))
    for a in range(3):
        out[:, a] = np.bincount(inverse, weights=xyz[:, a]) / counts
    return out


def concave_hull(pts, delta):
    """Appendix A: delete boundary edges longer than delta, longest first (Duckham chi-shape)."""
    if len(pts) < 3:
        return None
    tri = Delaunay(pts)
    simplices = tri.simplices
    alive = np.ones(len(simplices), dtype=bool)
    edge_faces = {}
    for f, s in enumerate(simplices):
        for i in range(3):
            e = (min(s[i], s[(i + 1) % 3]), max(s[i], s[(i + 1) % 3]))
            edge_faces.setdefault(e, []).append(f)
    on_boundary = np.zeros(len(pts), dtype=bool)
    heap = []
    for e, faces in edge_faces.items():
        if len(faces) == 1:
            on_boundary[list(e)] = True
            length = float(np.hypot(*(pts[e[0]] - pts[e[1]])))
            if length > delta:
                heapq.heappush(heap, (-length, e))
    boundary = {e for e, faces in edge_faces.items() if len(faces) == 1}
    while heap:
        _, e = heapq.heappop(heap)
        if e not in boundary:
            continue
        faces = [f for f in edge_faces[e] if alive[f]]
        if len(faces) != 1:
            continue
        f = faces[0]
        s = simplices[f]
        third = [v for v in s if v not in e][0]
        if on_boundary[third]:
            continue  # removing the triangle would make the hull non-simple
        alive[f] = False
        boundary.discard(e)
        on_boundary[third] = True
        for a in e:
            ne = (min(a, third), max(a, third))
            boundary.add(ne)
            length = float(np.hypot(*(pts[ne[0]] - pts[ne[1]])))
            if length > delta:
                heapq.heappush(heap, (-length, ne))
    # Chain the boundary edges into a ring.
    nxt = {}
    for a, b in boundary:
        nxt.setdefault(a, []).append(b)
        nxt.setdefault(b, []).append(a)
    start = next(iter(nxt))
    ring, prev, cur = [start], None, start
    while True:
        cand = [v for v in nxt[cur] if v != prev]
        if not cand or cand[0] == start:
            break
        prev, cur = cur, cand[0]
        ring.append(cur)
        if len(ring) > len(boundary):
            break
    return Polygon(pts[ring]).buffer(0) if len(ring) >= 3 else None


def plan_layer(filtered, z_ref, section, args):
    t = {}
    t0 = time.process_time()
    above = filtered[filtered[:, 2] > z_ref][:, :2]
    t1 = time.process_time()
    labels = DBSCAN(eps=args.eps, min_samples=args.min_pts).fit(above).labels_ if len(above) else np.array([])
    t2 = time.process_time()
    hulls = []
    for c in range(int(labels.max()) + 1 if len(labels) else 0):
        h = concave_hull(above[labels == c], args.delta)
        if h is not None and not h.is_empty:
            hulls.append(h)
    t3 = time.process_time()
    region = section.difference(unary_union(hulls)) if hulls else section
    t4 = time.process_time()
    minx, miny, maxx, maxy = section.bounds
    cx = 0.5 * (minx + maxx)
    on_length = 0.0
    for k in range(-args.nl, args.nl + 1):
        # lines along (dx, dy) through (cx + k dx, cy), long enough to cross the section
        x0 = cx + k * args.dx
        s = (maxy - miny) * args.dx / args.dy
        line = LineString([(x0 - s, miny - 1e-4), (x0 + s, maxy + 1e-4)])
        if line.bounds[2] < minx or line.bounds[0] > maxx:
            continue
        on_length += line.intersection(region).length
    t5 = time.process_time()
    t.update(slice=t1 - t0, dbscan=t2 - t1, hull=t3 - t2, region=t4 - t3, toolpath=t5 - t4)
    return t, on_length, len(above), len(hulls)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scan", required=True, help="XYZ text, metres")
    ap.add_argument("--rect", type=float, default=0.030, help="square cross-section edge (m), centred at 0,0")
    ap.add_argument("--voxel", type=float, default=0.0003, help="voxel edge (m)")
    ap.add_argument("--eps", type=float, default=0.0008, help="DBSCAN radius (m)")
    ap.add_argument("--min-pts", type=int, default=10, help="DBSCAN min samples")
    ap.add_argument("--delta", type=float, default=0.004, help="concave hull tolerance (m)")
    ap.add_argument("--h", type=float, default=0.0005, help="layer height (m)")
    ap.add_argument("--dx", type=float, default=0.001, help="zigzag line interval (m)")
    ap.add_argument("--dy", type=float, default=1.0, help="zigzag slope partner (m)")
    ap.add_argument("--nl", type=int, default=150, help="zigzag lines -nl..nl")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions; medians are reported")
    args = ap.parse_args()
    xyz = np.loadtxt(args.scan, comments="#")
    xyz = xyz[np.isfinite(xyz).all(axis=1)]
    half = 0.5 * args.rect
    section = box(-half, -half, half, half)
    runs = []
    for _ in range(args.repeat):
        t0 = time.process_time()
        filtered = voxel_grid(xyz, args.voxel)
        t_voxel = time.process_time() - t0
        inside = (np.abs(filtered[:, 0]) <= half) & (np.abs(filtered[:, 1]) <= half)
        z = filtered[inside, 2]
        zmin, zmax = float(z.min()), float(z.max())
        k = int(np.ceil((zmax - zmin) / args.h * (1 - 1e-12))) - 1 if zmax - zmin > args.h else 0
        layers = [plan_layer(filtered, zmin + (i + 1) * args.h, section, args) for i in range(k)]
        total = time.process_time() - t0
        runs.append((t_voxel, layers, total))
    med = lambda v: 1e3 * statistics.median(v)
    out = {
        "points": int(len(xyz)),
        "after_voxel": int(len(filtered)),
        "layers": len(runs[0][1]),
        "voxel_ms": med([r[0] for r in runs]),
        "total_ms": med([r[2] for r in runs]),
    }
    for stage in ("slice", "dbscan", "hull", "region", "toolpath"):
        out[stage + "_ms_per_layer"] = med([sum(l[0][stage] for l in r[1]) / max(1, len(r[1])) for r in runs])
    out["layer_ms"] = med([(r[2] - r[0]) / max(1, len(r[1])) for r in runs])
    out["points_above"] = [l[2] for l in runs[0][1]]
    out["clusters"] = [l[3] for l in runs[0][1]]
    out["laser_on_mm"] = [round(1e3 * l[1], 1) for l in runs[0][1]]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
