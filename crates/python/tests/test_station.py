"""Station and optimise: against `rehab-layout index --json` and `optimise --json`."""

import math

import numpy as np
import pytest

import rehab_layout as rl

BASES = [(0.6, -0.3, 0.0), (0.75, 0.1, -0.2), (0.4, -0.6, 0.3)]


def close(a, b, path="", tol=1e-9):
    """Recursive comparison of two JSON-like values, numbers to `tol` (relative)."""
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            close(a[k], b[k], f"{path}.{k}", tol)
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{path}: {len(a)} != {len(b)} entries"
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{i}]", tol)
    elif isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            assert a is None and b is None, f"{path}: {a} != {b}"
        elif math.isnan(a):
            assert math.isnan(b), f"{path}: {a} != {b}"
        else:
            assert a == pytest.approx(b, rel=tol, abs=tol), f"{path}: {a} != {b}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.mark.parametrize("base", BASES)
def test_index_matches_the_cli(cli, base):
    ref = cli("index", "--base", ",".join(map(str, base)))
    close(rl.Station().index(np.array(base)), ref)


def test_index_with_overrides_matches_the_cli_flags(cli):
    base = (0.6, -0.3, 0.0)
    ref = cli(
        "index", "--base", "0.6,-0.3,0", "--height", "1.62", "--side", "left",
        "--ik-policy", "best", "--collision", "check", "--handle", "0.1",
    )
    station = rl.Station(height=1.62, side="left", ik_policy="best", collision="check",
                         handle_length_m=0.1)
    close(station.index(base), ref)


def test_index_many_equals_index_base_by_base():
    station = rl.Station(collision="check", handle_length_m=0.1)
    rng = np.random.default_rng(5)
    bases = np.column_stack([rng.uniform(0.3, 0.9, 40), rng.uniform(-0.7, 0.3, 40), rng.uniform(-0.3, 0.3, 40)])
    many = station.index_many(bases)
    assert many["velocity"].shape == (40,) and many["feasible_poses"].dtype == np.int64
    for i in range(0, 40, 7):
        one = station.index(bases[i])
        assert many["velocity"][i] == one["velocity"]
        assert many["force"][i] == one["force"]
        assert many["feasible_poses"][i] == one["feasible_poses"]
    assert "feasible_poses" not in rl.Station().index_many(bases[:2])


def test_optimise_matches_the_cli_and_its_maps_hold_the_optimum(cli):
    ref = cli("optimise")
    got = rl.optimise()
    maps = [p.pop("map") for p in got["planes"]]
    ref.pop("elapsed_s")
    got.pop("elapsed_s")
    close(got, ref)
    for plane, m in zip(got["planes"], maps):
        nx, ny = len(m["x"]), len(m["y"])
        assert m["force"].shape == (nx, ny) and m["excluded"].dtype == bool
        assert np.all(m["force"][m["excluded"]] == 0)
        i, j = np.unravel_index(np.argmax(m["force"]), m["force"].shape)
        best = plane["grid"]["force"]
        assert m["force"][i, j] == best["value"]
        np.testing.assert_allclose([m["x"][i], m["y"][j]], best["base"][:2], atol=1e-12)


def test_optimise_reads_a_scenario_file_and_overrides(cli, repo, tmp_path):
    scenario = repo / "data" / "scenarios" / "clinic-h170.toml"
    ref = cli("optimise", str(scenario), "--robot", "ur10e", "--height", "1.6")
    got = rl.optimise(scenario, robot="ur10e", height=1.6)
    for p in got["planes"]:
        p.pop("map")
    ref.pop("elapsed_s")
    got.pop("elapsed_s")
    close(got, ref)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"height": -1.0}, "height"),
        ({"robot": "nope"}, "nope"),
        ({"ik_policy": "sideways"}, "ik_policy"),
        ({"no_such_key": 1}, "no_such_key"),
        ({"grid": {"step": 0.0}}, "grid.step"),
    ],
)
def test_bad_scenario_values_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        rl.Station(**kwargs)


def test_bad_bases_and_files_raise_value_error(tmp_path):
    station = rl.Station()
    with pytest.raises(ValueError, match="base: 2 values, expected 3"):
        station.index([0.1, 0.2])
    with pytest.raises(ValueError, match="bases: entry"):
        station.index_many([[0.1, 0.2, math.nan]])
    with pytest.raises(ValueError, match="missing.toml"):
        rl.optimise(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid]\nstep = 'wide'\n")
    with pytest.raises(ValueError, match="bad.toml"):
        rl.optimise(bad)
