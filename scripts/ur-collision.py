#!/usr/bin/env python3
"""Prints the [[collision]] block of a UR robot preset (crates/kinematics/data/robots/NAME.toml).

Capsule envelopes on the DH skeleton of the preset, sized from Universal Robots' own
description package (Universal_Robots_ROS2_Description, BSD-3-Clause):
  * radii: the half-widths of the collision meshes meshes/<model>/collision/*.stl
    (base: radius and height of base.stl; shoulder and elbow housings: shoulder.stl;
    upper arm: upperarm.stl; forearm: forearm.stl; wrists: the widest of wrist1-3.stl),
    rounded up to the millimetre;
  * the levels of the upper arm and the forearm along the parallel joint axes 2-4:
    shoulder_offset and elbow_offset of config/<model>/physical_parameters.yaml.

usage: scripts/ur-collision.py DESCRIPTION_CHECKOUT MODEL PRESET.toml [--levels SO,EO]
       (--levels overrides the two offsets, e.g. for the thesis model, whose DH table
        holds them as d2 and d2 + d3)
Needs numpy. Run from the project root; paste the output into the preset.
"""
import math, struct, sys, tomllib
import numpy as np

def vertices(path):
    b = open(path, "rb").read()
    n = struct.unpack("<I", b[80:84])[0]
    if 84 + 50 * n == len(b):
        a = np.frombuffer(b[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("x", "<u2")]))
        return a["v"].reshape(-1, 3).astype(float)
    rows = [l.split()[1:4] for l in b.decode(errors="ignore").splitlines() if l.strip().startswith("vertex")]
    return np.array(rows, dtype=float)

def up(v):
    return math.ceil(v * 1000 - 1e-9) / 1000

def main():
    repo, model, preset = sys.argv[1:4]
    mesh = lambda p: vertices(f"{repo}/meshes/{model}/collision/{p}.stl")
    half_x = lambda v: float(np.abs(v[:, 0]).max())
    base = mesh("base")
    r_base, h_base = up(float(np.abs(base[:, :2]).max())), up(float(base[:, 2].max()))
    r_sh, r_ua, r_fa = (up(half_x(mesh(p))) for p in ("shoulder", "upperarm", "forearm"))
    r_w = up(max(half_x(mesh(p)) for p in ("wrist1", "wrist2", "wrist3")))
    if "--levels" in sys.argv:
        so, eo = map(float, sys.argv[sys.argv.index("--levels") + 1].split(","))
    else:
        text = open(f"{repo}/config/{model}/physical_parameters.yaml").read()
        val = lambda k: float(text.split(k + ":")[1].split()[0])
        so, eo = val("shoulder_offset"), val("elbow_offset")
    j = tomllib.load(open(preset, "rb"))["joint"]
    d1, d2, d3, d4, d5, d6 = (r["d"] for r in j)
    a2, a3 = j[1]["a"], j[2]["a"]
    f = lambda v: f"{v + 0.0:.5g}"
    def capsule(link, name, a, b, r):
        print(f'[[collision]]\nlink = {link}\nname = "{name}"\nkind = "capsule"')
        print(f"a = [{', '.join(map(f, a))}]\nb = [{', '.join(map(f, b))}]\nradius = {r}\n")
    print(f'[[collision]]\nlink = 0\nname = "base"\nkind = "cylinder"\nradius = {r_base}\nlength = {h_base}')
    print(f"xyz = [0.0, 0.0, {f(h_base / 2)}]\n")
    capsule(0, "shoulder_pan_housing", (0, 0, h_base), (0, 0, d1), r_sh)
    capsule(1, "shoulder_housing", (0, 0, 0), (0, 0, so), r_sh)
    capsule(2, "upper_arm", (-a2, 0, so - d2), (0, 0, so - d2), r_ua)
    capsule(2, "elbow_housing", (0, 0, eo - d2), (0, 0, so - d2), r_sh)
    capsule(3, "forearm", (-a3, 0, eo - d2 - d3), (0, 0, eo - d2 - d3), r_fa)
    capsule(3, "wrist_1", (0, 0, eo - d2 - d3), (0, 0, d4), r_w)
    capsule(4, "wrist_2", (0, 0, 0), (0, 0, d5), r_w)
    capsule(5, "wrist_3", (0, 0, 0), (0, 0, max(d6 - r_w, 0.0)), r_w)

main()
