#![allow(missing_docs)] // gungraun's macros generate undocumented items
//! The performance gate: instruction counts (Valgrind's callgrind, through gungraun) of the hot
//! paths — FK, Jacobian, the UR closed-form IK, RNEA, gravity torques, the mass matrix, the numerical IK, a workspace-map point's
//! search, one station evaluation, a simulated session —
//! each held under its committed baseline (`benches/gate-baseline.toml`) plus a tolerance.
//!
//! Instruction counts do not move with the machine's load (wall-clock benchmarks on a 2-core CI
//! machine vary by ±15–20 %), so a limit of a few per cent holds. Run with
//! `scripts/perf-gate.sh` (installs Valgrind and gungraun-runner when missing); a count above
//! its limit makes the run exit with code 3. After a change that is meant to cost more (or
//! less), `scripts/perf-gate.sh --update` rewrites the baseline: say why in the commit.
//! docs/performance.md shows how to add a gate for your own station checks.

use exercise::session::{simulate, NullSink};
use exercise::subject::SubjectParams;
use exercise::ExerciseConfig;
use gungraun::{
    library_benchmark, library_benchmark_group, main, Callgrind, EventKind, LibraryBenchmarkConfig,
};
use kinematics::dynamics::{Wrench, GRAVITY};
use kinematics::ik::ur::UrSolver;
use kinematics::nalgebra::DMatrix;
use kinematics::{preset, Chain, Matrix6xX, Pose};
use optimiser::layout::Scenario;
use optimiser::station::{IkPolicy, Station};
use std::hint::black_box;

/// The committed baselines, `name = instructions`, and the tolerance.
const BASELINE: &str = include_str!("gate-baseline.toml");

#[derive(serde::Deserialize)]
struct Baseline {
    /// Allowed rise over a baseline, per cent.
    tolerance_percent: f64,
    /// Instructions per benchmark.
    instructions: std::collections::BTreeMap<String, u64>,
}

/// The configuration of benchmark `name`: a hard limit on its instructions at the baseline
/// plus the tolerance (no limit for a benchmark not in the baseline yet).
fn limit(name: &str) -> LibraryBenchmarkConfig {
    let b: Baseline = toml::from_str(BASELINE).expect("benches/gate-baseline.toml parses");
    let mut config = LibraryBenchmarkConfig::default();
    if let Some(&n) = b.instructions.get(name) {
        let max = (n as f64 * (1.0 + b.tolerance_percent / 100.0)).ceil() as u64;
        config.tool(Callgrind::default().hard_limits([(EventKind::Ir, max)]));
    }
    config
}

const Q_UR: [f64; 6] = [0.3, -1.2, 1.4, -0.9, 1.1, 0.4];
const Q_PANDA: [f64; 7] = [0.2, -0.4, 0.3, -2.0, 0.1, 1.8, 0.5];

/// Setups hand the benchmarks `'static` references (leaked: the process is one-shot), so that
/// no drop of a chain or station is counted with the call measured.
fn leak<T>(value: T) -> &'static T {
    Box::leak(Box::new(value))
}

fn robot(name: &str) -> &'static Chain {
    leak(preset::load(name).expect("a preset"))
}

#[library_benchmark(config = limit("fk_ur5e"))]
#[bench::q(args = ("ur5e"), setup = robot)]
fn fk_ur5e(chain: &Chain) -> Pose {
    black_box(chain.fk(black_box(&Q_UR)).unwrap())
}

#[library_benchmark(config = limit("fk_panda"))]
#[bench::q(args = ("panda"), setup = robot)]
fn fk_panda(chain: &Chain) -> Pose {
    black_box(chain.fk(black_box(&Q_PANDA)).unwrap())
}

fn with_jacobian(name: &str) -> (&'static Chain, &'static mut Matrix6xX) {
    let chain = robot(name);
    let j = Box::leak(Box::new(Matrix6xX::zeros(chain.dof())));
    (chain, j)
}

#[library_benchmark(config = limit("jacobian_ur5e"))]
#[bench::q(args = ("ur5e"), setup = with_jacobian)]
fn jacobian_ur5e((chain, j): (&Chain, &mut Matrix6xX)) -> Pose {
    black_box(chain.jacobian_into(black_box(&Q_UR), j).unwrap())
}

#[library_benchmark(config = limit("jacobian_panda"))]
#[bench::q(args = ("panda"), setup = with_jacobian)]
fn jacobian_panda((chain, j): (&Chain, &mut Matrix6xX)) -> Pose {
    black_box(chain.jacobian_into(black_box(&Q_PANDA), j).unwrap())
}

const QD: [f64; 7] = [0.5, -0.4, 0.3, 0.8, -0.6, 0.2, 0.7];
const QDD: [f64; 7] = [1.0, -0.7, 0.4, 0.9, 0.3, -0.5, 0.6];

/// A robot and an output of its joint count.
fn with_torques(name: &str) -> (&'static Chain, &'static mut [f64]) {
    let chain = robot(name);
    (chain, Box::leak(vec![0.0; chain.dof()].into_boxed_slice()))
}

fn with_mass_matrix(name: &str) -> (&'static Chain, &'static mut DMatrix<f64>) {
    let chain = robot(name);
    let n = chain.dof();
    (chain, Box::leak(Box::new(DMatrix::zeros(n, n))))
}

/// The configuration of a robot's joint count from the fixed test states.
fn state(chain: &Chain) -> &'static [f64] {
    if chain.dof() == 6 {
        &Q_UR
    } else {
        &Q_PANDA
    }
}

fn rnea((chain, tau): (&Chain, &mut [f64])) -> f64 {
    let n = chain.dof();
    chain
        .inverse_dynamics_into(
            black_box(state(chain)),
            &QD[..n],
            &QDD[..n],
            &GRAVITY,
            &Wrench::ZERO,
            tau,
        )
        .unwrap();
    black_box(tau[0])
}

#[library_benchmark(config = limit("rnea_ur5e"))]
#[bench::q(args = ("ur5e"), setup = with_torques)]
fn rnea_ur5e(setup: (&Chain, &mut [f64])) -> f64 {
    rnea(setup)
}

#[library_benchmark(config = limit("rnea_panda"))]
#[bench::q(args = ("panda"), setup = with_torques)]
fn rnea_panda(setup: (&Chain, &mut [f64])) -> f64 {
    rnea(setup)
}

#[library_benchmark(config = limit("gravity_ur5e"))]
#[bench::q(args = ("ur5e"), setup = with_torques)]
fn gravity_ur5e((chain, tau): (&Chain, &mut [f64])) -> f64 {
    chain
        .gravity_torques_into(black_box(&Q_UR), &GRAVITY, tau)
        .unwrap();
    black_box(tau[0])
}

#[library_benchmark(config = limit("gravity_panda"))]
#[bench::q(args = ("panda"), setup = with_torques)]
fn gravity_panda((chain, tau): (&Chain, &mut [f64])) -> f64 {
    chain
        .gravity_torques_into(black_box(&Q_PANDA), &GRAVITY, tau)
        .unwrap();
    black_box(tau[0])
}

#[library_benchmark(config = limit("mass_matrix_ur5e"))]
#[bench::q(args = ("ur5e"), setup = with_mass_matrix)]
fn mass_matrix_ur5e((chain, m): (&Chain, &mut DMatrix<f64>)) -> f64 {
    chain.mass_matrix_into(black_box(&Q_UR), m).unwrap();
    black_box(m[(0, 0)])
}

#[library_benchmark(config = limit("mass_matrix_panda"))]
#[bench::q(args = ("panda"), setup = with_mass_matrix)]
fn mass_matrix_panda((chain, m): (&Chain, &mut DMatrix<f64>)) -> f64 {
    chain.mass_matrix_into(black_box(&Q_PANDA), m).unwrap();
    black_box(m[(0, 0)])
}

fn ur_problem() -> (&'static UrSolver, Pose) {
    let chain = robot("ur5e");
    let target = chain.fk(&Q_UR).unwrap();
    let solver = leak(UrSolver::new(chain).unwrap());
    // One solve before the measured one: its result's allocation then finds the heap settled
    // (glibc consolidates its free lists on the first large request after the setup's
    // frees, some 3,000 instructions that depend on what the setup allocated, not on IK).
    drop(black_box(solver.solve(&target)));
    (solver, target)
}

#[library_benchmark(config = limit("ur_ik_all_branches"))]
#[bench::q(setup = ur_problem)]
fn ur_ik_all_branches((solver, target): (&UrSolver, Pose)) -> kinematics::ik::ur::UrIkResult {
    black_box(solver.solve(black_box(&target)))
}

/// The UR5e read from its URDF (the embedded description, no DH table attached): the closed
/// form on the table `kinematics::dh_fit` fitted to it (the fit is the setup's).
fn ur_urdf_problem() -> (&'static UrSolver, Pose) {
    let (xml, root, tip) = preset::urdf("ur5e").expect("an embedded UR5e URDF");
    let chain = leak(kinematics::urdf::parse(xml, "ur5e.urdf", root, tip).unwrap());
    let target = chain.fk(&Q_UR).unwrap();
    let solver = leak(UrSolver::new(chain).unwrap());
    assert!(solver.recognised_from_joints());
    drop(black_box(solver.solve(&target)));
    (solver, target)
}

#[library_benchmark(config = limit("ur_ik_all_branches_urdf"))]
#[bench::q(setup = ur_urdf_problem)]
fn ur_ik_all_branches_urdf((solver, target): (&UrSolver, Pose)) -> kinematics::ik::ur::UrIkResult {
    black_box(solver.solve(black_box(&target)))
}

/// The Panda's closed form at one last-joint value, and the sweep of one target's whole
/// self-motion with it (scored by the elbow angle, unchecked, so the count is the sweep's
/// own).
fn panda_closed_form() -> (&'static kinematics::ik::panda::PandaSolver, Pose) {
    let chain = robot("panda");
    let solver = leak(kinematics::ik::panda::PandaSolver::new(chain).unwrap());
    (solver, chain.fk(&Q_PANDA).unwrap())
}

#[library_benchmark(config = limit("panda_closed_form_at_q7"))]
#[bench::q(setup = panda_closed_form)]
fn panda_closed_form_at_q7((solver, target): (&kinematics::ik::panda::PandaSolver, Pose)) -> usize {
    black_box(solver.solve(black_box(&target), Q_PANDA[6]).len())
}

#[library_benchmark(config = limit("panda_self_motion_sweep"))]
#[bench::q(setup = panda_closed_form)]
fn panda_self_motion_sweep((solver, target): (&kinematics::ik::panda::PandaSolver, Pose)) -> usize {
    let swept =
        optimiser::numerics::self_motion::sweep(solver, black_box(&target), None, |s| Ok(s.q[3]));
    black_box(swept.unwrap().len())
}

/// The thesis station (patient IK solved in setup), one policy, and a one-thread rayon pool
/// made of the calling thread: the evaluation's parallel loops then run where callgrind counts
/// (it counts the benchmark function's own thread).
fn station(policy: IkPolicy) -> (&'static Station, &'static rayon::ThreadPool) {
    let mut scenario = Scenario::thesis();
    scenario.station.ik_policy = policy;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .use_current_thread()
        .build()
        .expect("a one-thread pool");
    (
        leak(scenario.station().expect("the thesis station")),
        leak(pool),
    )
}

#[library_benchmark(config = limit("station_evaluation_seeded"))]
#[bench::thesis_base(args = (IkPolicy::Seeded), setup = station)]
fn station_evaluation_seeded((s, pool): (&Station, &rayon::ThreadPool)) -> f64 {
    let base = kinematics::Vector3::new(-0.2, 1.1, 0.0);
    pool.install(|| black_box(s.scores(black_box(&base)).unwrap().velocity))
}

#[library_benchmark(config = limit("station_evaluation_best"))]
#[bench::thesis_base(args = (IkPolicy::Best), setup = station)]
fn station_evaluation_best((s, pool): (&Station, &rayon::ThreadPool)) -> f64 {
    let base = kinematics::Vector3::new(-0.2, 1.1, 0.0);
    pool.install(|| black_box(s.scores(black_box(&base)).unwrap().velocity))
}

/// The Panda, a reachable target (the flange at `Q_PANDA`) and a start away from it.
fn panda_problem() -> (&'static Chain, Pose) {
    let chain = robot("panda");
    (chain, chain.fk(&Q_PANDA).unwrap())
}

#[library_benchmark(config = limit("numerical_ik_panda"))]
#[bench::q(setup = panda_problem)]
fn numerical_ik_panda((chain, target): (&Chain, Pose)) -> f64 {
    let options = kinematics::ik::IkOptions::default()
        .with_tolerances(1e-6, 1e-6)
        .with_restarts(0);
    let seed = [0.0, -0.5, 0.0, -2.2, 0.0, 1.6, 0.8];
    black_box(
        kinematics::ik::solve(chain, black_box(&target), &seed, &options)
            .unwrap()
            .position_error,
    )
}

/// One workspace-map point's own search (seed 001's orientation): a reachable point, then one
/// inside the reach spheres that the flange cannot reach in that orientation (every start
/// fails).
fn map_points() -> (
    &'static optimiser::workspace::PointSolver<'static>,
    [Pose; 2],
) {
    let chain = robot("panda");
    let r = optimiser::workspace::paper_flange_rotation();
    let at = |x, y, z| Pose::from_parts(kinematics::Translation3::new(x, y, z), r);
    (
        leak(optimiser::workspace::PointSolver::new(chain)),
        [at(0.3, 0.5, -0.05), at(-0.6, 0.0, 0.6)],
    )
}

#[library_benchmark(config = limit("map_point_panda"))]
#[bench::reachable_and_not(setup = map_points)]
fn map_point_panda(
    (solver, targets): (&optimiser::workspace::PointSolver<'static>, [Pose; 2]),
) -> usize {
    let mut jac = Matrix6xX::zeros(7);
    let index = optimiser::workspace::MapIndex::Yoshikawa;
    let seed = optimiser::workspace::Redundancy::Seed;
    let reached = targets
        .iter()
        .filter(|t| {
            solver
                .solve_point(black_box(t), seed, &index, &mut jac)
                .unwrap()
                .is_some()
        })
        .count();
    assert_eq!(reached, 1, "one point reachable, one not");
    black_box(reached)
}

/// One repetition of the typical patient in a later session (not the first trial, which
/// the model makes several times longer).
fn one_repetition() -> (ExerciseConfig, SubjectParams) {
    let cfg = ExerciseConfig {
        repetitions: 1,
        ..ExerciseConfig::default()
    };
    let subject = SubjectParams {
        prior_sessions: 1,
        ..SubjectParams::patient()
    };
    (cfg, subject)
}

#[library_benchmark(config = limit("session_one_repetition"))]
#[bench::patient(setup = one_repetition)]
fn session_one_repetition((cfg, subject): (ExerciseConfig, SubjectParams)) -> u64 {
    black_box(simulate(&cfg, &subject, 1, &mut NullSink).unwrap().steps)
}

#[library_benchmark(config = limit("session_one_repetition_logged"))]
#[bench::patient(setup = one_repetition)]
fn session_one_repetition_logged((cfg, subject): (ExerciseConfig, SubjectParams)) -> usize {
    let mut sink = exercise::log::McapSink::new(
        std::io::Cursor::new(Vec::with_capacity(1 << 20)),
        exercise::log::LogOptions::default(),
    )
    .unwrap();
    simulate(&cfg, &subject, 1, &mut sink).unwrap();
    black_box(sink.finish().unwrap().into_inner().len())
}

library_benchmark_group!(
    name = kinematics_group;
    benchmarks = fk_ur5e, fk_panda, jacobian_ur5e, jacobian_panda, ur_ik_all_branches,
        ur_ik_all_branches_urdf, panda_closed_form_at_q7, panda_self_motion_sweep
);

library_benchmark_group!(
    name = dynamics_group;
    benchmarks = rnea_ur5e, rnea_panda, gravity_ur5e, gravity_panda, mass_matrix_ur5e,
        mass_matrix_panda
);

library_benchmark_group!(
    name = station_group;
    benchmarks = station_evaluation_seeded, station_evaluation_best
);

library_benchmark_group!(
    name = workspace_group;
    benchmarks = numerical_ik_panda, map_point_panda
);

library_benchmark_group!(
    name = session_group;
    benchmarks = session_one_repetition, session_one_repetition_logged
);

main!(
    library_benchmark_groups = kinematics_group,
    dynamics_group,
    station_group,
    workspace_group,
    session_group
);
