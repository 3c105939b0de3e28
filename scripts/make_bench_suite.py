#!/usr/bin/env python3
"""Writes the benchmark suite of data/bench/ (run from anywhere; python3 only, no modules
beyond the standard library). cellsat_bench runs every problem it finds there.

    python3 scripts/make_bench_suite.py

Every case has a fixed seed, so the files are the same on every run; they are committed,
and this script is how they were made. The suite (data/bench/README.md):
  - sat16, sat28, sat128: copies of data/examples (the paper's three sizes);
  - ten more problems of 128 cells: structured (block to boom, boom to block, plate to
    block, block to plate, plate to tower, plate to satellite) and random (connected
    random bodies of basic cells, and of mixed cells with functional faces);
  - plate512_block, plate1024_block: a 32 x 16 plate into an 8 x 8 x 8 block and a
    32 x 32 plate into a 16 x 8 x 8 block.

What makes a problem valid (cellsat_plan check): the same multiset of types in both
configurations, each body connected, no functional face against a cell, and the arm on
two interface faces that face empty positions and reach each other. The arm is always put
on the +z faces of two basic cells at one height, two apart along x, with nothing above
them: the default arm reaches that pair (docs/input-formats.md).
"""
import os
import random
import shutil

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "data", "bench")
EXAMPLES = os.path.join(ROOT, "data", "examples")

PREFIX = {"controller": "ctl", "computation": "cmp", "navigation": "nav", "power": "pwr",
          "thruster": "thr", "communication": "com", "solar_panel": "sol"}
BASIC = ["controller", "computation", "navigation", "power"]
DIRS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
        "+z": (0, 0, 1), "-z": (0, 0, -1)}
OPPOSITE = {"+x": "-x", "-x": "+x", "+y": "-y", "-y": "+y", "+z": "-z", "-z": "+z"}


def add(p, d):
    return (p[0] + d[0], p[1] + d[1], p[2] + d[2])


def box(nx, ny, nz, origin=(0, 0, 0)):
    return [(origin[0] + x, origin[1] + y, origin[2] + z)
            for z in range(nz) for y in range(ny) for x in range(nx)]


def random_shape(rng, n):
    """A random connected body of n positions grown from the origin, biased towards
    positions with many neighbours so that it stays compact enough to carry cells over."""
    cells = [(0, 0, 0)]
    taken = {(0, 0, 0)}
    while len(cells) < n:
        best = None
        for _ in range(3):
            p = add(rng.choice(cells), DIRS[rng.choice(sorted(DIRS))])
            if p in taken:
                continue
            score = sum(add(p, d) in taken for d in DIRS.values())
            if best is None or score > best[0]:
                best = (score, p)
        if best is not None:
            taken.add(best[1])
            cells.append(best[1])
    return cells


def free_dirs(at, occupied):
    return [d for d in sorted(DIRS) if add(at, DIRS[d]) not in occupied]


def orientation_for(cell_type, at, occupied, rng, claimed=frozenset()):
    """An orientation whose functional faces face empty positions, or None (no
    orientation fits) — basic cells need none. Thrusters and antennas carry their
    functional face on local +z, panels on local +x and -x. No functional face faces a
    position in `claimed` (one another functional face faces already): functional parts
    reach into the position they face, and two in one position can meet, which makes a
    body that cannot be (docs/input-formats.md)."""
    free = [d for d in free_dirs(at, occupied) if add(at, DIRS[d]) not in claimed]
    if cell_type in ("thruster", "communication"):
        if not free:
            return False
        z = rng.choice(free)
        x = rng.choice([d for d in sorted(DIRS) if d not in (z, OPPOSITE[z])])
        return (z, x)
    if cell_type == "solar_panel":
        axes = [d for d in free if OPPOSITE[d] in free]
        if not axes:
            return False
        x = rng.choice(axes)
        z = rng.choice([d for d in sorted(DIRS) if d not in (x, OPPOSITE[x])])
        return (z, x)
    return None


def dress(rng, shape, types):
    """Puts `types` on the positions of `shape`: specialized cells first, each where some
    orientation keeps its functional faces clear. Returns [(type, at, orientation)] or
    None when a specialized cell fits nowhere."""
    occupied = set(shape)
    slots = list(shape)
    rng.shuffle(slots)
    order = sorted(types, key=lambda t: t in BASIC)  # specialized first
    out = []
    claimed = set()  # positions that a functional face faces
    for t in order:
        for k, at in enumerate(slots):
            o = orientation_for(t, at, occupied, rng, claimed)
            if o is False:
                continue
            if o is not None:
                z, x = o
                faces = [z] if t in ("thruster", "communication") else [x, OPPOSITE[x]]
                claimed.update(add(at, DIRS[d]) for d in faces)
            out.append((t, at, o))
            del slots[k]
            break
        else:
            return None
    out.sort(key=lambda c: (c[1][2], c[1][1], c[1][0]))
    return out


def arm_pair(cells):
    """Two basic cells at one height, two apart along x, with their +z faces free: the
    first such pair from the top of the body down (the arm stands on its top)."""
    occupied = {c[1] for c in cells}
    by_at = {c[1]: c for c in cells}
    for c in sorted(cells, key=lambda c: (-c[1][2], c[1][1], c[1][0])):
        other = by_at.get(add(c[1], (2, 0, 0)))
        if c[0] not in BASIC or other is None or other[0] not in BASIC:
            continue
        if add(c[1], (0, 0, 1)) in occupied or add(other[1], (0, 0, 1)) in occupied:
            continue
        return c, other
    return None


def orientation_text(o):
    return "" if o is None else ", orientation: {z: %s, x: %s}" % o


def config_text(cells, ids, arm, indent):
    pad = " " * indent
    lines = [pad + "format: cellsat-config", pad + "version: 1", pad + "catalog: default",
             pad + "cells:"]
    for cid, (t, at, o) in zip(ids, cells):
        name = "id: %s, " % cid if cid else ""
        lines.append(pad + "  - {%stype: %s, at: [%d, %d, %d]%s}" % (name, t, *at, orientation_text(o)))
    if arm:
        lines.append(pad + "arm: [{cell: %s, face: +z}, {cell: %s, face: +z}]" % arm)
    return "\n".join(lines) + "\n"


def write_case(name, title, initial, expected, named_expected=0, rng=None):
    """Writes data/bench/NAME.yaml, one file with both configurations inline. The first
    `named_expected` expected cells of each basic type name the initial cell that must
    fill them (the rest may be filled by any cell of their type)."""
    assert sorted(c[0] for c in initial) == sorted(c[0] for c in expected), name
    counters = {}
    ids = []
    for t, _, _ in initial:
        counters[t] = counters.get(t, 0) + 1
        ids.append("%s%03d" % (PREFIX[t], counters[t]))
    by_type = {}
    for cid, (t, _, _) in zip(ids, initial):
        by_type.setdefault(t, []).append(cid)
    expected_ids = []
    used = {}
    for t, _, _ in expected:
        k = used.get(t, 0)
        used[t] = k + 1
        expected_ids.append(by_type[t][k] if t in BASIC and k < named_expected else "")
    pair = arm_pair(initial)
    assert pair is not None, name
    arm = tuple(ids[initial.index(c)] for c in pair)
    text = "# %s\n# Written by scripts/make_bench_suite.py; do not edit by hand.\n" % title
    text += "format: cellsat-problem\nversion: 1\nname: %s\n" % name
    text += "initial:\n" + config_text(initial, ids, arm, 2)
    text += "expected:\n" + config_text(expected, expected_ids, None, 2)
    text += "placement: free\n"
    with open(os.path.join(OUT, name + ".yaml"), "w") as f:
        f.write(text)


def basic_types(rng, n):
    return [rng.choice(BASIC) for _ in range(n)]


def structured(name, title, seed, initial_shape, expected_shape, named=0):
    """Basic cells of random types on two given shapes (no orientations needed)."""
    rng = random.Random(seed)
    types = basic_types(rng, len(initial_shape))
    assert len(initial_shape) == len(expected_shape), name
    initial = [(t, at, None) for t, at in zip(types, initial_shape)]
    shuffled = types[:]
    rng.shuffle(shuffled)
    expected = [(t, at, None) for t, at in zip(shuffled, expected_shape)]
    write_case(name, title, initial, expected, named)


def satellite(core, thrusters, antennas, wing):
    """As data/examples/make_examples.py: a core block, thrusters under its first
    columns (nozzles down), antennas on every other column of its top, two panel wings."""
    nx, ny, nz = core
    cells = [["basic", at, None] for at in box(nx, ny, nz)]
    columns = [(x, y) for y in range(ny) for x in range(nx)]
    for (x, y) in columns[:thrusters]:
        cells.append(["thruster", (x, y, -1), ("-z", "+x")])
    for (x, y) in columns[::2][:antennas]:
        cells.append(["communication", (x, y, nz), ("+z", "+x")])
    depth, height = wing
    x = nx // 2
    for side in (-1, 1):
        for d in range(1, depth + 1):
            y = -d if side < 0 else ny - 1 + d
            for z in range(height):
                cells.append(["solar_panel", (x, y, z), ("+z", "+x")])
    return cells


def plate_to_satellite(name, title, seed, shape, plate_size):
    rng = random.Random(seed)
    expected = satellite(*shape)
    for c in expected:
        if c[0] == "basic":
            c[0] = rng.choice(BASIC)
    types = [c[0] for c in expected]
    rng.shuffle(types)
    plate = box(plate_size[0], plate_size[1], 1)
    assert len(plate) == len(types), (name, len(plate), len(types))
    initial = []
    for t, at in zip(types, plate):
        o = None
        if t in ("thruster", "communication"):
            o = ("+z", "+x")
        elif t == "solar_panel":
            o = ("+x", "+z")  # the panels (local ±x) point up and down
        initial.append((t, at, o))
    write_case(name, title, initial, [tuple(c) for c in expected], named_expected=2)


def random_case(name, title, seed, n, mixed):
    rng = random.Random(seed)
    for _ in range(100):
        if mixed:
            types = basic_types(rng, n - n // 4) + [rng.choice(["thruster", "communication", "solar_panel"])
                                                   for _ in range(n // 4)]
        else:
            types = basic_types(rng, n)
        initial = dress(rng, random_shape(rng, n), types)
        expected = dress(rng, random_shape(rng, n), types)
        if initial is None or expected is None or arm_pair(initial) is None:
            continue
        write_case(name, title, initial, expected, named_expected=1)
        return
    raise SystemExit("%s: no valid random problem in 100 attempts" % name)


def copy_example(name):
    folder = os.path.join(OUT, name)
    os.makedirs(folder, exist_ok=True)
    for f in ("problem.yaml", "initial.yaml", "expected.yaml"):
        shutil.copyfile(os.path.join(EXAMPLES, name, f), os.path.join(folder, f))


def main():
    os.makedirs(OUT, exist_ok=True)
    for name in ("sat16", "sat28", "sat128"):
        copy_example(name)
    structured("block_to_boom", "128 cells: a 4 x 4 x 8 block into a 2 x 2 x 32 boom along x",
               701, box(4, 4, 8), box(32, 2, 2))
    structured("boom_to_block", "128 cells: a 32 x 2 x 2 boom along x into an 8 x 4 x 4 block",
               702, box(32, 2, 2), box(8, 4, 4))
    structured("plate_to_block", "128 cells: a 16 x 8 plate into an 8 x 4 x 4 block",
               703, box(16, 8, 1), box(8, 4, 4), named=2)
    structured("block_to_plate", "128 cells: an 8 x 4 x 4 block into a 16 x 8 plate",
               704, box(8, 4, 4), box(16, 8, 1))
    structured("plate_to_tower", "128 cells: a 16 x 8 plate into a 4 x 4 x 8 tower",
               705, box(16, 8, 1), box(4, 4, 8))
    plate_to_satellite("plate_to_satellite",
                       "128 cells: a 16 x 8 plate into a satellite (4 x 4 x 5 core, 8 thrusters, "
                       "8 antennas, two 4 x 4 panel wings)",
                       706, ((4, 4, 5), 8, 8, (4, 4)), (16, 8))
    random_case("random_basic_a", "128 cells: two random connected bodies of basic cells",
                707, 128, mixed=False)
    random_case("random_basic_b", "128 cells: two random connected bodies of basic cells",
                708, 128, mixed=False)
    random_case("random_mixed_a", "128 cells: two random bodies, a quarter thrusters, antennas "
                "and panels with their functional faces clear", 709, 128, mixed=True)
    random_case("random_mixed_b", "128 cells: two random bodies, a quarter thrusters, antennas "
                "and panels with their functional faces clear", 710, 128, mixed=True)
    structured("plate512_block", "512 cells: a 32 x 16 plate into an 8 x 8 x 8 block",
               512, box(32, 16, 1), box(8, 8, 8))
    structured("plate1024_block", "1024 cells: a 32 x 32 plate into a 16 x 8 x 8 block",
               1024, box(32, 32, 1), box(16, 8, 8))


if __name__ == "__main__":
    main()
