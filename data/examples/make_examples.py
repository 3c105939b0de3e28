#!/usr/bin/env python3
"""Writes the example problems of data/examples/ (run from anywhere; no dependencies).

Each example turns a flat plate, as the cells might be stowed, into a deployed
satellite: a core of basic cells, thrusters under it (nozzles down), antennas on top
and solar-panel wings on its sides. Cell types are spread over the plate with a fixed
seed, so the files are reproducible. The sizes follow the paper's three examples.
"""
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))
PREFIX = {"controller": "ctl", "computation": "cmp", "navigation": "nav", "power": "pwr",
          "thruster": "thr", "communication": "com", "solar_panel": "sol"}
BASIC = ["controller", "computation", "navigation", "power"]


def orientation_text(o):
    return "" if o is None else ", orientation: {z: %s, x: %s}" % o


def satellite(core, thrusters, antennas, wing):
    """Expected shape: core (nx, ny, nz) block at the origin; thrusters under the first
    `thrusters` columns; antennas on top of the first `antennas` columns; two panel
    wings (depth, height) on the -y and +y sides, one cell thick at x = nx // 2."""
    nx, ny, nz = core
    cells = []
    columns = [(x, y) for y in range(ny) for x in range(nx)]
    for z in range(nz):
        for (x, y) in columns:
            cells.append(["basic", (x, y, z), None])
    for (x, y) in columns[:thrusters]:
        cells.append(["thruster", (x, y, -1), ("-z", "+x")])
    # Antennas on every other column so that they stand apart.
    tops = columns[::2][:antennas]
    for (x, y) in tops:
        cells.append(["communication", (x, y, nz), ("+z", "+x")])
    depth, height = wing
    x = nx // 2
    for side in (-1, 1):
        for d in range(1, depth + 1):
            y = -d if side < 0 else ny - 1 + d
            for z in range(height):
                cells.append(["solar_panel", (x, y, z), ("+z", "+x")])
    return cells


def plate(width, length):
    return [(x, y, 0) for y in range(length) for x in range(width)]


def write(name, title, basic_counts, shape, plate_size, expected_ids, seed):
    rng = random.Random(seed)
    expected = satellite(*shape)
    # Assign basic types to the core positions in order of basic_counts.
    basic_types = [t for t, n in basic_counts for _ in range(n)]
    k = 0
    for c in expected:
        if c[0] == "basic":
            c[0] = basic_types[k]
            k += 1
    assert k == len(basic_types), (k, len(basic_types))
    types = [c[0] for c in expected]
    positions = plate(*plate_size)
    assert len(positions) == len(types), (len(positions), len(types))
    # Spread the types over the plate; specialized cells point their functional faces
    # off the plate (up, or along z for the panels' x axis).
    shuffled = types[:]
    rng.shuffle(shuffled)
    counters = {}
    initial = []
    for t, at in zip(shuffled, positions):
        counters[t] = counters.get(t, 0) + 1
        cid = "%s%02d" % (PREFIX[t], counters[t])
        o = None
        if t in ("thruster", "communication"):
            o = ("+z", "+x")
        elif t == "solar_panel":
            o = ("+x", "+z")  # local ±x (the panels) point up and down
        initial.append((cid, t, at, o))
    # The arm rests on the +z faces of two basic cells two apart along x.
    by_at = {c[2]: c for c in initial}
    first, second = next((c, by_at[(c[2][0] + 2, c[2][1], 0)]) for c in initial
                         if c[1] in BASIC and (c[2][0] + 2, c[2][1], 0) in by_at
                         and by_at[(c[2][0] + 2, c[2][1], 0)][1] in BASIC)
    folder = os.path.join(HERE, name)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "initial.yaml"), "w") as f:
        f.write("# %s: the initial configuration, a %d x %d plate.\n" % (title, *plate_size))
        f.write("format: cellsat-config\nversion: 1\ncatalog: default\ncells:\n")
        for cid, t, at, o in initial:
            f.write("  - {id: %s, type: %s, at: [%d, %d, %d]%s}\n" % (cid, t, *at, orientation_text(o)))
        f.write("arm: [{cell: %s, face: +z}, {cell: %s, face: +z}]\n" % (first[0], second[0]))
    ids = {}
    for t, n in expected_ids:
        ids[t] = n
    with open(os.path.join(folder, "expected.yaml"), "w") as f:
        f.write("# %s: the expected configuration, a satellite with a %d x %d x %d core.\n" % (title, *shape[0]))
        f.write("# Cells without an id may be filled by any cell of their type.\n")
        f.write("format: cellsat-config\nversion: 1\ncatalog: default\ncells:\n")
        named = {}
        for t, at, o in expected:
            cid = ""
            if ids.get(t, 0) > named.get(t, 0):
                named[t] = named.get(t, 0) + 1
                cid = "id: %s%02d, " % (PREFIX[t], named[t])
            f.write("  - {%stype: %s, at: [%d, %d, %d]%s}\n" % (cid, t, *at, orientation_text(o)))
    with open(os.path.join(folder, "problem.yaml"), "w") as f:
        f.write("# %s\n" % title)
        f.write("format: cellsat-problem\nversion: 1\nname: %s\n" % name)
        f.write("initial: initial.yaml\nexpected: expected.yaml\nplacement: free\n")


write("sat16", "16 cells (the paper's Example 1 size)",
      [("controller", 2), ("computation", 2), ("navigation", 2), ("power", 2)],
      ((2, 2, 2), 4, 2, (1, 1)), (4, 4), [("controller", 1)], seed=16)
write("sat28", "28 cells (the paper's Example 2 size)",
      [("controller", 4), ("computation", 5), ("navigation", 4), ("power", 5)],
      ((3, 3, 2), 4, 2, (1, 2)), (7, 4), [("controller", 1)], seed=28)
write("sat128", "128 cells (the paper's Example 3 size)",
      [("controller", 16), ("computation", 24), ("navigation", 16), ("power", 24)],
      ((4, 4, 5), 16, 8, (3, 4)), (8, 16), [("controller", 2)], seed=128)
