#!/usr/bin/env python3
"""Writes crates/optimiser/tests/data/slsqp-reference-h170.csv: the patient's postures for the 18
cloud points at h = 1.70 m (right arm) found by SciPy's SLSQP (Kraft's original Fortran code) on
the toolbox's `ikcon` cost from q0 = [0, 0, 0, 90, 90, 0, 0] deg within the joint limits, with
SciPy's defaults (ftol 1e-6, 100 iterations, forward-difference gradients).

It is an independent check of `optimiser::station::human_ik::solve_sqp` (the `slsqp` crate, a
Rust translation of NLopt's SLSQP) written from docs/models.md alone: the arm's DH table and
limits (§2), the cloud (§4) and the cost (§5.1).

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy numpy
    /tmp/venv/bin/python scripts/slsqp-reference.py
"""
import os
import numpy as np
from scipy.optimize import minimize
import scipy

H = np.pi / 2
ARM, FOREARM, HAND, GRIP = 0.2737, 0.2482, 0.1802, 0.506  # h = 1.70 m (docs/models.md §2)
ROWS = [(0, 0, H, H), (0, 0, H, H), (-ARM, 0, H, H), (0, 0, -H, 0),
        (-FOREARM, 0, H, 0), (0, 0, H, H), (0, -GRIP * HAND, -H, 0)]  # (d, a, alpha, offset)
LIMITS = np.radians([(-90, 90), (-120, 90), (-90, 90), (0, 150), (0, 90), (-70, 70), (-25, 35)])
BASE = np.eye(4)
BASE[:3, :3] = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]
TOOL = np.diag([-1.0, -1.0, 1.0, 1.0])
REACH = sum(abs(d) + abs(a) for d, a, _, _ in ROWS)
Q0 = np.radians([0, 0, 0, 90, 90, 0, 0])
LABELS = ["A", "B", "C", "D", "E", "F", "G", "H", "I",
          "A'", "B'", "C'", "D'", "E'", "F'", "G'", "H'", "I'"]
ANGLES = [(90, 90), (70, 90), (110, 90), (90, 60), (70, 60), (110, 60),
          (90, 120), (70, 120), (110, 120)]


def dh(theta, d, a, alpha):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1]])


def fk(q):
    t = BASE.copy()
    for qi, (d, a, alpha, offset) in zip(q, ROWS):
        t = t @ dh(qi + offset, d, a, alpha)
    return t @ TOOL


def targets():
    limb = ARM + FOREARM + HAND
    out = []
    for radius in (5 / 6 * limb, limb / 2):
        for theta, phi in ANGLES:
            t, p = np.radians(theta), np.radians(phi)
            r0 = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
            c, s = np.cos(np.radians(phi - 90)), np.sin(np.radians(phi - 90))
            rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
            pose = np.eye(4)
            pose[:3, :3] = r0 @ rz
            pose[:3, 3] = radius * np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])
            out.append(pose)
    return out


def main():
    weights = np.diag([1, 1, 1, 3 / REACH])
    path = os.path.join(os.path.dirname(__file__), "..", "crates", "optimiser", "tests", "data",
                        "slsqp-reference-h170.csv")
    with open(path, "w") as f:
        f.write(f"# SciPy {scipy.__version__} SLSQP from q0 on the ikcon cost; written by "
                "scripts/slsqp-reference.py\n")
        f.write("label,q1,q2,q3,q4,q5,q6,q7,gap_mm,cost\n")
        for label, target in zip(LABELS, targets()):
            inverse = np.linalg.inv(target)
            cost = lambda q: np.sum(((inverse @ fk(q) - np.eye(4)) @ weights) ** 2)
            r = minimize(cost, Q0, method="SLSQP", bounds=[tuple(b) for b in LIMITS])
            gap = np.linalg.norm(fk(r.x)[:3, 3] - target[:3, 3]) * 1e3
            q = ",".join(f"{v:.6f}" for v in np.degrees(r.x))
            f.write(f"{label},{q},{gap:.4f},{r.fun:.6e}\n")
    print("wrote", os.path.normpath(path))


if __name__ == "__main__":
    main()
