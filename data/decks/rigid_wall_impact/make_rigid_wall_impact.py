#!/usr/bin/env python3
"""Generates block_impact.k: an elastic steel block (4 x 4 x 4 one-point hexes, 0.1 m cube) at
10 m/s into a fixed planar rigid wall, 2 ms (impact, rebound, free flight).

    python3 data/decks/rigid_wall_impact/make_rigid_wall_impact.py

What it checks (README.md): the total energy is conserved (elastic material, frictionless wall
enforced as a constraint: drift < 1 %), the block rebounds, and with the coarse mesh the
hourglass energy stays below 10 % of the peak internal energy (stiffness hourglass control IHQ 4).
"""
from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from kwriter import Deck, card  # noqa: E402

N, SIZE, V0 = 4, 0.1, 10.0


def deck() -> Deck:
    d = Deck("elastic block (4x4x4 hexes) at 10 m/s into a rigid wall")
    d.kw("CONTROL_TERMINATION", card(2.0e-3))
    d.kw("CONTROL_TIMESTEP", card(0.0, 0.9))
    d.kw("DATABASE_GLSTAT", card(1.0e-5))
    d.kw("DATABASE_MATSUM", card(1.0e-5))
    d.kw("DATABASE_RWFORC", card(1.0e-5))
    d.kw("DATABASE_BINARY_D3PLOT", card(2.0e-4))
    d.kw("MAT_ELASTIC", card(1, 7800.0, 2.0e11, 0.3))
    d.kw("SECTION_SOLID", card(1, 1))
    d.kw("HOURGLASS", card(1, 4, 0.05))
    d.kw("PART", "block", card(1, 1, 1, 0, 1))
    h = SIZE / N
    nid = lambda i, j, k: 1 + i + (N + 1) * (j + (N + 1) * k)  # noqa: E731
    d.nodes([(nid(i, j, k), 0.001 + i * h, j * h, k * h)
             for k in range(N + 1) for j in range(N + 1) for i in range(N + 1)])
    rows = []
    for k in range(N):
        for j in range(N):
            for i in range(N):
                rows.append((len(rows) + 1, 1, nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                             nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1), nid(i, j + 1, k + 1)))
    d.elements("ELEMENT_SOLID", rows)
    d.kw("INITIAL_VELOCITY", card(0), card(-V0, 0.0, 0.0))
    d.kw("RIGIDWALL_PLANAR", card(0), card(0.0, 0.0, 0.0, 1.0, 0.0, 0.0))
    d.kw("DATABASE_HISTORY_NODE", card(nid(0, 0, 0), nid(N, N, N)))
    return d


if __name__ == "__main__":
    deck().write(os.path.join(HERE, "block_impact.k"))
    print("wrote block_impact.k")
