#!/usr/bin/env python3
"""Golden values of the joint-space dynamics, computed by Pinocchio (an independent C++
implementation: `pip install pin`), for crates/kinematics/tests/dynamics.rs.

For each embedded URDF (crates/kinematics/data/robots/ur5e.urdf, panda.urdf: the `ur5e` and
`panda` presets with their link inertials) at random states (seeded, reproducible):
  q   uniform in [-pi, pi] rad, qd in [-2, 2] rad/s, qdd in [-5, 5] rad/s^2;
  tau = rnea(q, qd, qdd)                  (gravity 9.81 m/s^2 along -z, Pinocchio's default),
  g   = computeGeneralizedGravity(q),
  M   = crba(q) (upper triangle, mirrored), written row by row.
A third file, ur5e-loaded.csv, adds a 3 kg payload in the tool frame (centre of mass
(0.01, -0.02, 0.05) m, tensor diag(0.004, 0.005, 0.003) kg m^2) and a wrench that the tool
exerts on its environment at the tool0 origin (force, moment in world axes, uniform in
[-50, 50] N and [-5, 5] N m): Pinocchio's external forces act *on* the robot, in each joint's
frame about its origin, so the script gives joint 6 the opposite wrench moved there.

Writes crates/kinematics/tests/fixtures/dynamics/{ur5e,panda,ur5e-loaded}.csv (17 significant
digits). Run from the project root with Pinocchio's Python package:
  python3 scripts/dynamics-goldens.py     (pinocchio 4.1.0 made the committed files)
"""
import numpy as np
import pinocchio as pin

ROBOTS = "crates/kinematics/data/robots"
OUT = "crates/kinematics/tests/fixtures/dynamics"
PAYLOAD = (3.0, np.array([0.01, -0.02, 0.05]), np.diag([0.004, 0.005, 0.003]))

def states(n, rng, count):
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)) for _ in range(count)]

def write(path, n, rows, extra=()):
    names = [f"{k}{i + 1}" for k in ("q", "qd", "qdd") for i in range(n)] + list(extra)
    names += [f"tau{i + 1}" for i in range(n)] + [f"g{i + 1}" for i in range(n)]
    names += [f"m{i + 1}_{j + 1}" for i in range(n) for j in range(n)]
    with open(path, "w") as f:
        f.write(f"# pinocchio {pin.__version__}, scripts/dynamics-goldens.py\n")
        f.write(",".join(names) + "\n")
        for r in rows:
            f.write(",".join(f"{v:.17g}" for v in r) + "\n")

def plain(name, tip, seed, count):
    model = pin.buildModelFromUrdf(f"{ROBOTS}/{name}.urdf")
    data = model.createData()
    rng = np.random.default_rng(seed)
    rows = []
    for q, qd, qdd in states(model.nq, rng, count):
        tau = pin.rnea(model, data, q, qd, qdd).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        rows.append(np.concatenate([q, qd, qdd, tau, g, m.reshape(-1)]))
    write(f"{OUT}/{name}.csv", model.nq, rows)

def loaded(seed, count):
    model = pin.buildModelFromUrdf(f"{ROBOTS}/ur5e.urdf")
    tool = model.getFrameId("tool0")
    last = model.frames[tool].parentJoint
    mass, com, tensor = PAYLOAD
    payload = pin.Inertia(mass, com, tensor)
    model.inertias[last] = model.inertias[last] + model.frames[tool].placement.act(payload)
    data = model.createData()
    rng = np.random.default_rng(seed)
    rows = []
    for q, qd, qdd in states(model.nq, rng, count):
        force, moment = rng.uniform(-50, 50, 3), rng.uniform(-5, 5, 3)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        tip = data.oMf[tool].translation
        on_robot = pin.SE3(np.eye(3), tip).act(pin.Force(-force, -moment))
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[last] = data.oMi[last].actInv(on_robot)
        tau = pin.rnea(model, data, q, qd, qdd, fext).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        rows.append(np.concatenate([q, qd, qdd, force, moment, tau, g, m.reshape(-1)]))
    write(f"{OUT}/ur5e-loaded.csv", model.nq, rows, ["fx", "fy", "fz", "mx", "my", "mz"])

plain("ur5e", "tool0", 1, 1000)
plain("panda", "panda_link8", 2, 1000)
loaded(3, 300)
