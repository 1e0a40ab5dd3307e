#!/usr/bin/env python3
"""Reads a .vtu file with meshio (an independent reader) and prints it as text
for test_frames.cpp: one line per array, its name then its values, each in the
repr that reads back as the same double.

    vtu_to_text.py FILE.vtu > FILE.txt
lines: "points x0 y0 z0 x1 ...", "cells TYPE n0 n1 ..." per cell block,
"point NAME v...", "cell NAME v..." (components flattened).
"""
import sys

import meshio


def line(name, values):
    print(name, " ".join(repr(float(v)) for v in values))


def main(path):
    m = meshio.read(path)
    line("points", m.points.ravel())
    for block in m.cells:
        print("cells", block.type, " ".join(str(int(v)) for v in block.data.ravel()))
    for name, values in m.point_data.items():
        line("point " + name, values.ravel())
    for name, blocks in m.cell_data.items():
        line("cell " + name, [v for b in blocks for v in b.ravel()])


if __name__ == "__main__":
    main(sys.argv[1])
