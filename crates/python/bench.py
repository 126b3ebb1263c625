"""Benchmarks of the Python package, beside Pinocchio's bindings in the same process.

    pip install ./crates/python pin        # from the repository root
    python crates/python/bench.py [--cli target/release/rehab-layout]

Prints, each measured in this run (these machines are noisy: compare the ratios):
1. per-call overhead: `Robot.fk(q)` against `pin.forwardKinematics` + `pin.updateFramePlacement`
   (+ `.homogeneous`, the same 4 × 4 array) on the same URDF (the UR5 of tests/fixtures);
2. `Robot.fk_many` on 10⁶ UR5e configurations against a Python loop of `Robot.fk` and a loop of
   Pinocchio's calls (10⁵ iterations each, scaled);
3. `Station.index_many` of the ~1,000 bases of a grid against the CLI's own per-base cost, the
   `rehab-layout optimise --json` grid of the same bases and station (elapsed_s / cells).
Every figure is the best of several repeats.
"""

import argparse
import json
import pathlib
import subprocess
import tempfile
import time
import timeit

import numpy as np

import rehab_layout as rl

REPO = pathlib.Path(__file__).resolve().parents[2]
URDF = REPO / "tests" / "fixtures" / "urdf" / "ur_description__urdf__ur5_robot.urdf"

SCENARIO = """
name = "bench-grid"
exclusion = []                 # every base evaluated
[patient]
height = 1.70
[robot]
preset = "ur5e-thesis"
[grid]
x = [-1.5, 1.5]
y = [-1.5, 1.5]
step = 0.1
[[plane]]
name = "I"
z = 0.0
[[objectives]]
kind = "force"
[refine]
enabled = false
"""


def per_call(f, number):
    """The best time of one call (s) over 7 repeats of `number` calls."""
    return min(timeit.repeat(f, number=number, repeat=7)) / number


def bench_fk_overhead():
    import pinocchio as pin

    robot = rl.Robot.from_urdf(URDF, "base_link", "tool0")
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    fid = model.getFrameId("tool0")
    q = np.array([0.3, -1.1, 0.9, -0.6, 1.3, 0.2])
    pin.forwardKinematics(model, data, q)
    ours = robot.fk(q)
    theirs = pin.updateFramePlacement(model, data, fid).homogeneous
    # The same robot from the same file: the two must agree before they are timed.
    assert np.allclose(ours, theirs, atol=1e-12), (ours, theirs)

    def pin_fk():
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, fid).homogeneous

    def pin_fk_only():
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, fid)

    t_ours = per_call(lambda: robot.fk(q), 20000)
    t_pin = per_call(pin_fk, 20000)
    t_pin_bare = per_call(pin_fk_only, 20000)
    print("1. per-call fk (UR5 URDF, one configuration, Python call to a 4x4 result)")
    print(f"   rehab_layout Robot.fk                                   {t_ours * 1e6:7.2f} us")
    print(f"   pin forwardKinematics + updateFramePlacement + .homogeneous {t_pin * 1e6:7.2f} us")
    print(f"   pin forwardKinematics + updateFramePlacement (no array)  {t_pin_bare * 1e6:7.2f} us")
    print(f"   ratio ours / pin: {t_ours / t_pin:.2f} (target <= 1.5); against the bare pin calls {t_ours / t_pin_bare:.2f}")
    return model, data, fid


def bench_fk_many(model, data, fid):
    import pinocchio as pin

    robot = rl.Robot.preset("ur5e")
    n = 1_000_000
    qs = np.random.default_rng(0).uniform(-np.pi, np.pi, (n, 6))
    t_many = min(timeit.repeat(lambda: robot.fk_many(qs), number=1, repeat=5))
    loop_n = 100_000
    sub = qs[:loop_n]

    def ours_loop():
        for q in sub:
            robot.fk(q)

    def pin_loop():
        for q in sub:
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacement(model, data, fid).homogeneous

    t_loop = min(timeit.repeat(ours_loop, number=1, repeat=3)) * n / loop_n
    t_pin = min(timeit.repeat(pin_loop, number=1, repeat=3)) * n / loop_n
    print(f"2. 10^6 UR5e configurations ({n:,} poses; loops timed over {loop_n:,} and scaled)")
    print(f"   Robot.fk_many                {t_many:7.3f} s")
    print(f"   Python loop of Robot.fk      {t_loop:7.3f} s   ratio {t_loop / t_many:6.1f}x (target >= 20)")
    print(f"   Python loop of Pinocchio     {t_pin:7.3f} s   ratio {t_pin / t_many:6.1f}x (target >= 10)")


def bench_index_many(cli):
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "grid.toml"
        path.write_text(SCENARIO)
        station = rl.Station(path)
        xs = np.round(np.arange(-1.5, 1.5 + 1e-9, 0.1), 10)
        bases = np.array([(x, y, 0.0) for x in xs for y in xs])
        station.index_many(bases[:8])
        t_py = min(timeit.repeat(lambda: station.index_many(bases), number=1, repeat=5))
        runs = []
        for _ in range(5):
            out = subprocess.run([cli, "optimise", str(path), "--json"], capture_output=True, check=True, text=True)
            runs.append(json.loads(out.stdout)["elapsed_s"])
        t_cli = min(runs)
        ours = station.index_many(bases)
        direct = rl.optimise(path)["planes"][0]["map"]["force"].ravel()
        assert np.array_equal(ours["force"], direct), "index_many and the grid disagree"
    n = len(bases)
    print(f"3. the layout index at {n} bases (thesis station, all cores)")
    print(f"   Station.index_many           {t_py * 1e3:8.1f} ms  ({t_py / n * 1e6:6.1f} us per base)")
    print(f"   CLI optimise grid, same bases {t_cli * 1e3:8.1f} ms  ({t_cli / n * 1e6:6.1f} us per base)")
    print(f"   ratio Python / CLI: {t_py / t_cli:.3f} (target <= 1.10)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", default=str(REPO / "target" / "release" / "rehab-layout"))
    args = ap.parse_args()
    print(f"rehab_layout {rl.__version__}; started {time.strftime('%Y-%m-%d %H:%M:%S')}")
    model, data, fid = bench_fk_overhead()
    bench_fk_many(model, data, fid)
    bench_index_many(args.cli)


if __name__ == "__main__":
    main()
