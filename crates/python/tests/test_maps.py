"""workspace_map and place: against the CLI's map.csv and `place --json`, and FK."""

import csv
import math

import numpy as np
import pytest

import rehab_layout as rl


def read_map_csv(path):
    rows = [r for r in csv.reader(l for l in open(path) if not l.startswith("#"))]
    header, body = rows[0], rows[1:]
    return header, body


def test_map_matches_the_cli_map_csv(cli, tmp_path):
    out = tmp_path / "map"
    cli("map", "--robot", "ur5e", "--step", "0.15", "--out", str(out), json_out=False)
    header, body = read_map_csv(out / "map.csv")
    m = rl.workspace_map("ur5e", step=0.15)
    assert len(body) == len(m["points"])
    for row, p, idx, ok, q in zip(body, m["points"], m["index"], m["reachable"], m["joints"]):
        np.testing.assert_allclose([float(v) for v in row[:3]], p, atol=1e-12)
        assert (row[4] == "true") == ok
        if ok:
            assert float(row[3]) == pytest.approx(idx, rel=1e-9, abs=1e-12)
            # The CSV gives the joints in degrees.
            np.testing.assert_allclose(np.radians([float(v) for v in row[5:]]), q, atol=1e-9)
        else:
            assert math.isnan(idx) and np.all(np.isnan(q))


def test_every_reachable_point_is_reached_at_the_flange_rotation_with_its_index():
    robot = rl.Robot.preset("panda")
    m = rl.workspace_map(robot, bounds=[0.2, 0.6, -0.3, 0.3, 0.2, 0.6], step=0.1)
    rotation = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)
    assert m["reachable"].sum() > 0
    for p, idx, q in zip(m["points"][m["reachable"]], m["index"][m["reachable"]], m["joints"][m["reachable"]]):
        t = robot.fk(q)
        np.testing.assert_allclose(t[:3, 3], p, atol=1e-6)
        np.testing.assert_allclose(t[:3, :3], rotation, atol=1e-6)
        assert idx == pytest.approx(robot.yoshikawa(q), rel=1e-9)


def test_place_matches_the_cli(cli):
    ref = cli("place", "--robot", "ur5e", "--arc", "0.6,0,90")
    got = rl.place("ur5e", arc=[0.6, 0.0, math.pi / 2])
    best = got["best"]["scored"]
    assert best["m_min"] == pytest.approx(ref["m_opt"], rel=1e-9)
    assert best["placement"]["a"] == pytest.approx(ref["best"]["a"], abs=1e-12)
    assert best["placement"]["b"] == pytest.approx(ref["best"]["b"], abs=1e-12)
    assert math.degrees(best["placement"]["beta"]) == pytest.approx(ref["best"]["beta_deg"], abs=1e-9)
    assert got["search"]["feasible"] == ref["feasible"] and got["search"]["tried"] == ref["tried"]
    assert got["slice"] == ref["slice"]
    grid = got["best_beta_map"]
    assert grid.shape == (len(got["search"]["a_values"]), len(got["search"]["b_values"]))
    assert np.nanmax(grid) <= best["m_min"] + 1e-12


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: rl.workspace_map("ur5e", step=0.0), "step"),
        (lambda: rl.workspace_map("ur5e", bounds=[0, 1]), "bounds: 2 values, expected 6"),
        (lambda: rl.workspace_map("ur5e", index="beauty"), "beauty"),
        (lambda: rl.workspace_map("ur5e", direction=[0, 0, 1]), "direction"),
        (lambda: rl.workspace_map("ur5e", redundancy="any"), "redundancy"),
        (lambda: rl.workspace_map(42), "robot"),
        (lambda: rl.place("ur5e"), "arc"),
        (lambda: rl.place("ur5e", arc=[-0.6, 0, 1]), "arc"),
        (lambda: rl.place("ur5e", arc=[0.6, 0, 1], slice="w=3"), "slice"),
    ],
)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()
