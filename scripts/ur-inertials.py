#!/usr/bin/env python3
"""Prints the [[inertial]] block of a UR e-Series preset (crates/kinematics/data/robots/NAME.toml).

From Universal Robots' description package (Universal_Robots_ROS2_Description, BSD-3-Clause),
config/<model>/physical_parameters.yaml: the link masses, the centres of mass and the inertia
tensors, which that file gives in the ROS link frames of urdf/ur_macro.xacro (the tensor in a
frame turned by `rotation` from the link frame). The file's own comments name the DH frame of
Universal Robots' "DH parameters for calculations of kinematics and dynamics" page ("model"):
  shoulder, wrist_1:  p_DH = Rx(-90°) p_ROS           (x, z, -y)
  upper_arm, forearm: p_DH = p_ROS + (|a|, 0, 0)       (a = a2, a3 of the preset's table)
  wrist_2:            p_DH = Rx(+90°) p_ROS           (x, -z, y)
  wrist_3:            p_DH = p_ROS
so each body is moved into its DH frame: com_DH = R com_ROS + t, I_DH = R R_rpy I R_rpyᵀ Rᵀ.

usage: scripts/ur-inertials.py DESCRIPTION_CHECKOUT MODEL PRESET.toml
Needs numpy and PyYAML. Paste the output into the preset.
"""
import math, sys, tomllib
import numpy as np
import yaml

def rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

def rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rxx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rxx

def fmt(v):
    v = 0.0 if abs(v) < 1e-15 else v
    return repr(float(round(v, 12)))

def main():
    repo, model, preset = sys.argv[1:4]
    params = yaml.safe_load(open(f"{repo}/config/{model}/physical_parameters.yaml"))["inertia_parameters"]
    joints = tomllib.load(open(preset, "rb"))["joint"]
    a2, a3 = abs(joints[1]["a"]), abs(joints[2]["a"])
    to_dh = {
        "shoulder": (rx(-math.pi / 2), np.zeros(3)),
        "upper_arm": (np.eye(3), np.array([a2, 0, 0])),
        "forearm": (np.eye(3), np.array([a3, 0, 0])),
        "wrist_1": (rx(-math.pi / 2), np.zeros(3)),
        "wrist_2": (rx(math.pi / 2), np.zeros(3)),
        "wrist_3": (np.eye(3), np.zeros(3)),
    }
    for k, (link, (r, t)) in enumerate(to_dh.items(), start=1):
        c = params["center_of_mass"][f"{link}_cog"]
        com = r @ np.array([c["x"], c["y"], c["z"]]) + t
        o = params["rotation"][link]
        ri = rpy(o["roll"], o["pitch"], o["yaw"])
        i = params["tensor"][link]
        tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]])
        dh = r @ ri @ tensor @ ri.T @ r.T
        six = [dh[0, 0], dh[1, 1], dh[2, 2], dh[0, 1], dh[0, 2], dh[1, 2]]
        print(f"[[inertial]]\n# {link}_link\nlink = {k}\nmass = {params[f'{link}_mass']}")
        print(f"com = [{', '.join(fmt(v) for v in com)}]")
        print(f"inertia = [{', '.join(fmt(v) for v in six)}]\n")

main()
