#!/usr/bin/env python3
"""How much border each spatial order gives T threads (docs/performance.md, twenty-first round).

The threads take contiguous index ranges of the particles. A particle whose state a lower range
reads (a pair of the list across two ranges, counted on its upper side) is border: its cache
lines cross between cores every step. This counts the border's share of the particles for both
`[integration] sort_order`s, on uniform random positions at nu = 0.6, radii uniform in
[0.5, 1.5], pairs within a_i + a_j + 0.1, on the engine's sort grid (spatial_sort.cpp).
A count, not a timing: the machines here have 2 cores.
Usage: tests/benchmarks/sort_order_border.py [N ...]   (default 5000 125000)
"""
import sys

import numpy as np


def spread(v):
    v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
    for s, m in [(32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                 (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)]:
        v = (v | (v << np.uint64(s))) & np.uint64(m)
    return v


def pairs_within(x, r, L, skin):
    """Every pair (a, b) with |x_a - x_b| (minimum image) < r_a + r_b + skin, by a cell list."""
    reach = 2 * r.max() + skin
    m = max(3, int(L // reach))
    c = np.minimum((x / L * m).astype(np.int64), m - 1)
    key = (c[:, 2] * m + c[:, 1]) * m + c[:, 0]
    order = np.argsort(key, kind="stable")
    start = np.searchsorted(key[order], np.arange(m ** 3 + 1))
    found = []
    offsets = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]
    for cell in range(m ** 3):
        a = order[start[cell]:start[cell + 1]]
        if len(a) == 0:
            continue
        cz, cy, cx = cell // (m * m), cell // m % m, cell % m
        for dx, dy, dz in offsets:
            other = (((cz + dz) % m) * m + (cy + dy) % m) * m + (cx + dx) % m
            b = order[start[other]:start[other + 1]]
            if len(b) == 0:
                continue
            d = x[a][:, None, :] - x[b][None, :, :]
            d -= L * np.round(d / L)
            close = np.sum(d * d, axis=2) < (r[a][:, None] + r[b][None, :] + skin) ** 2
            ia, ib = np.nonzero(close)
            keep = a[ia] < b[ib]
            found.append(np.stack([a[ia][keep], b[ib][keep]], axis=1))
    return np.unique(np.concatenate(found), axis=0)


def main():
    counts = [int(a) for a in sys.argv[1:]] or [5000, 125000]
    rng = np.random.default_rng(1)
    print(f"{'N':>8} {'threads':>7} {'rows of cells':>14} {'Morton':>8}")
    for n in counts:
        r = rng.uniform(0.5, 1.5, n)
        L = (4 / 3 * np.pi * np.sum(r ** 3) / 0.6) ** (1 / 3)
        x = rng.uniform(0, L, (n, 3))
        cells = 2
        while cells < L / (2 * r.mean()):
            cells *= 2
        c = np.minimum((x / L * cells).astype(np.uint64), np.uint64(cells - 1))
        keys = {"rows": (c[:, 2] * np.uint64(cells) + c[:, 1]) * np.uint64(cells) + c[:, 0],
                "morton": spread(c[:, 0]) | (spread(c[:, 1]) << np.uint64(1)) | (spread(c[:, 2]) << np.uint64(2))}
        pairs = pairs_within(x, r, L, 0.1)
        for threads in (2, 4, 8, 16):
            share = {}
            for name, key in keys.items():
                pos = np.empty(n, np.int64)
                pos[np.argsort(key, kind="stable")] = np.arange(n)
                part = pos * threads // n
                across = part[pairs[:, 0]] != part[pairs[:, 1]]
                upper = np.where(pos[pairs[:, 0]] > pos[pairs[:, 1]], pairs[:, 0], pairs[:, 1])[across]
                share[name] = len(np.unique(upper)) / n
            print(f"{n:>8} {threads:>7} {share['rows']:>14.3f} {share['morton']:>8.3f}")


if __name__ == "__main__":
    main()
