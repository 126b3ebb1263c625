"""Robot: forward kinematics, Jacobian, IK, measures and dynamics, against the CLI, numpy
and the published DH table."""

import math

import numpy as np
import pytest

import rehab_layout as rl

Q = np.array([0.17, -1.05, 0.87, -0.52, 1.40, 0.35])


def cli_q(q):
    return ",".join(f"{math.degrees(v):.17g}" for v in q)


@pytest.mark.parametrize("name", ["ur5e", "ur5e-thesis", "panda"])
def test_fk_and_jacobian_match_the_cli(cli, name):
    robot = rl.Robot.preset(name)
    rng = np.random.default_rng(7)
    for _ in range(5):
        lo, hi = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
        q = rng.uniform(np.maximum(lo, -3.0), np.minimum(hi, 3.0))
        ref = cli("fk", "--robot", name, "--q", cli_q(q), "--jacobian")
        t = robot.fk(q)
        # The CLI reads degrees printed to 17 digits: the same radians to the last bit or two.
        np.testing.assert_allclose(t[:3, 3], ref["position"], atol=1e-12)
        np.testing.assert_allclose(t[:3, :3], ref["rotation"], atol=1e-12)
        np.testing.assert_array_equal(t[3], [0, 0, 0, 1])
        np.testing.assert_allclose(robot.jacobian(q), ref["jacobian"], atol=1e-12)


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
    )


def test_fk_is_the_product_of_the_published_dh_table():
    # Universal Robots' published UR5e table (standard DH): d, a, alpha per joint.
    table = [
        (0.1625, 0.0, math.pi / 2),
        (0.0, -0.425, 0.0),
        (0.0, -0.3922, 0.0),
        (0.1333, 0.0, math.pi / 2),
        (0.0997, 0.0, -math.pi / 2),
        (0.0996, 0.0, 0.0),
    ]
    robot = rl.Robot.preset("ur5e")
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, 6)
        t = np.eye(4)
        for qi, (d, a, alpha) in zip(q, table):
            t = t @ dh(qi, d, a, alpha)
        np.testing.assert_allclose(robot.fk(q), t, atol=1e-14)


def twist_of(t0, t1, h):
    """The finite-difference twist (linear, angular) between two poses h apart."""
    v = (t1[:3, 3] - t0[:3, 3]) / h
    dr = t1[:3, :3] @ t0[:3, :3].T
    w = np.array([dr[2, 1] - dr[1, 2], dr[0, 2] - dr[2, 0], dr[1, 0] - dr[0, 1]]) / (2 * h)
    return np.concatenate([v, w])


@pytest.mark.parametrize("name", ["ur5e", "panda"])
def test_jacobian_matches_central_differences_of_fk(name):
    robot = rl.Robot.preset(name)
    q = np.linspace(0.2, 1.1, robot.dof) * np.where(np.arange(robot.dof) % 2, -1, 1)
    q = np.clip(q, robot.joint_limits[:, 0] + 0.1, robot.joint_limits[:, 1] - 0.1)
    h = 1e-6
    j = robot.jacobian(q)
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        col = twist_of(robot.fk(q - dq), robot.fk(q + dq), 2 * h)
        # Central differences: O(h²) truncation, ~1e-10 rounding at h = 1e-6.
        np.testing.assert_allclose(j[:, i], col, atol=1e-8)


def test_fk_many_equals_fk_row_by_row():
    robot = rl.Robot.preset("ur5e")
    qs = np.random.default_rng(1).uniform(-3, 3, (1000, 6))
    many = robot.fk_many(qs)
    assert many.shape == (1000, 4, 4)
    for i in range(0, 1000, 97):
        np.testing.assert_array_equal(many[i], robot.fk(qs[i]))
    assert robot.fk_many(np.zeros((0, 6))).shape == (0, 4, 4)


def test_ik_returns_a_configuration_that_reaches_the_target():
    robot = rl.Robot.preset("ur5e")
    target = robot.fk(Q)
    q = robot.ik(target, seed=Q + 0.1)
    np.testing.assert_allclose(robot.fk(q), target, atol=1e-6)
    assert np.all(q >= robot.joint_limits[:, 0]) and np.all(q <= robot.joint_limits[:, 1])


def test_ik_of_an_unreachable_pose_raises_no_solution():
    robot = rl.Robot.preset("ur5e")
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.5]
    with pytest.raises(rl.NoSolution, match="position error"):
        robot.ik(far)
    with pytest.raises(rl.NoSolution, match="no closed-form solution"):
        robot.ik_all(far)


def test_ik_all_gives_eight_branches_that_all_reach_the_target(cli):
    robot = rl.Robot.preset("ur5e")
    target = robot.fk(Q)
    sol = robot.ik_all(target)
    assert sol["q"].shape == (8, 6) and len(set(sol["branch"])) == 8
    for q in sol["q"]:
        np.testing.assert_allclose(robot.fk(q), target, atol=1e-9)
    assert any(np.allclose(q, Q, atol=1e-9) for q in sol["q"])
    with pytest.raises(ValueError):
        rl.Robot.preset("panda").ik_all(rl.Robot.preset("panda").fk(np.zeros(7)))


def test_measures_agree_with_numpy_on_the_jacobian():
    robot = rl.Robot.preset("ur5e")
    j = robot.jacobian(Q)
    s = np.linalg.svd(j, compute_uv=False)
    assert robot.yoshikawa(Q) == pytest.approx(math.sqrt(np.linalg.det(j @ j.T)), rel=1e-9)
    assert robot.inverse_condition(Q) == pytest.approx(s[-1] / s[0], rel=1e-9)
    e = robot.ellipsoids(Q, convention="textbook")
    mu = np.sort(np.linalg.eigvalsh(j[:3] @ j[:3].T))[::-1]
    # Yoshikawa's velocity ellipsoid: semi-axes √μ along the eigenvectors of Jp Jpᵀ.
    np.testing.assert_allclose(e["velocity"]["semi_axes"], np.sqrt(mu), rtol=1e-9)
    np.testing.assert_allclose(e["force"]["semi_axes"], np.sort(1 / np.sqrt(mu))[::-1], rtol=1e-9)
    axes = e["velocity"]["axes"]
    np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-12)
    thesis = robot.ellipsoids(Q)
    np.testing.assert_allclose(thesis["force"]["semi_axes"], np.sqrt(mu), rtol=1e-9)


def test_dynamics_are_consistent_with_each_other_and_the_jacobian():
    robot = rl.Robot.preset("panda")
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.5])
    zero = np.zeros(7)
    g = robot.gravity_torques(q)
    np.testing.assert_allclose(robot.inverse_dynamics(q, zero, zero), g, atol=1e-10)
    m = robot.mass_matrix(q)
    np.testing.assert_allclose(m, m.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(m) > 0)
    qdd = np.linspace(-1, 1, 7)
    no_gravity = np.zeros(3)
    np.testing.assert_allclose(
        robot.inverse_dynamics(q, zero, qdd, gravity=no_gravity), m @ qdd, atol=1e-10
    )
    f = np.array([0.0, 0.0, -50.0])
    tau = robot.inverse_dynamics(q, zero, zero, gravity=no_gravity, force=f)
    np.testing.assert_allclose(tau, robot.jacobian(q)[:3].T @ f, atol=1e-10)
    assert robot.torque_limits.shape == (7,)


def test_urdf_import_matches_the_cli(cli, repo):
    urdf = repo / "tests" / "fixtures" / "urdf" / "ur_description__urdf__ur5_robot.urdf"
    robot = rl.Robot.from_urdf(urdf, "base_link", "tool0")
    assert robot.dof == 6 and robot.joint_names[0] == "shoulder_pan_joint"
    ref = cli("fk", "--urdf", str(urdf), "--base-link", "base_link", "--tip-link", "tool0",
              "--q", cli_q(Q), "--jacobian")
    t = robot.fk(Q)
    np.testing.assert_allclose(t[:3, 3], ref["position"], atol=1e-12)
    np.testing.assert_allclose(t[:3, :3], ref["rotation"], atol=1e-12)
    np.testing.assert_allclose(robot.jacobian(Q), ref["jacobian"], atol=1e-12)
    # The CB3 UR5's URDF carries its inertials: the dynamics work on it.
    assert robot.gravity_torques(Q).shape == (6,)
    # Its joints match a UR DH table: the closed form solves it like a preset.
    sol = robot.ik_all(t)
    assert sol["q"].shape == (8, 6)
    for q in sol["q"]:
        np.testing.assert_allclose(robot.fk(q), t, atol=1e-9)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: r.fk([0.0] * 5), "q: 5 values, expected 6"),
        (lambda r: r.fk([0.0, 0.0, math.nan, 0.0, 0.0, 0.0]), "q: entry 2 is NaN"),
        (lambda r: r.fk_many(np.zeros((3, 4))), r"Q: shape \[3, 4\], expected \(N, 6\)"),
        (lambda r: r.jacobian([math.inf] * 6), "q: entry 0 is inf"),
        (lambda r: r.ik(np.eye(3)), r"target: shape \[3, 3\], expected \(4, 4\)"),
        (lambda r: r.ik(np.diag([1.0, 1.0, 2.0, 1.0])), "target"),
        (lambda r: r.ellipsoids(Q, convention="other"), "convention"),
        (lambda r: r.gravity_torques(Q, gravity=[0.0, 9.81]), "gravity: 2 values"),
    ],
)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call(rl.Robot.preset("ur5e"))


def test_unknown_preset_and_missing_urdf_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="ur5e"):
        rl.Robot.preset("nope")
    with pytest.raises(ValueError, match="missing.urdf"):
        rl.Robot.from_urdf(tmp_path / "missing.urdf", "base", "tool")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/></robot")
    with pytest.raises(ValueError, match="bad.urdf"):
        rl.Robot.from_urdf(bad, "a", "b")
