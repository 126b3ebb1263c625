//! `rehab-layout ik`: inverse kinematics, numerical from a seed or every closed-form branch.

use crate::error::{CliError, CliResult};
use crate::robot::{joints_from_cli, joints_to_cli, RobotArgs};
use crate::values;
use clap::Args;
use kinematics::ik::{self, ur::UrSolver, IkOptions};
use kinematics::{pose_from_rows, wrap_angle, Chain, Pose};
use serde::Serialize;

/// Options of `ik`.
#[derive(Debug, Args)]
pub(crate) struct IkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Target position X,Y,Z in metres (world frame).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    position: String,
    /// Target rotation matrix, row by row: R11,R12,R13,R21,...,R33 (identity if omitted).
    #[arg(long, value_name = "R11,...,R33", allow_hyphen_values = true)]
    rotation: Option<String>,
    /// Seed configuration: degrees (revolute), metres (prismatic) (default: zeros, clamped into the joint limits).
    #[arg(long, value_name = "D1,...", allow_hyphen_values = true)]
    seed: Option<String>,
    /// Every closed-form solution (UR-family robots only).
    #[arg(long)]
    all: bool,
    /// Match the position only (numerical solver).
    #[arg(long, conflicts_with = "all")]
    position_only: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct SolutionOut {
    q_deg: Vec<f64>,
    position_error_m: f64,
    orientation_error_rad: f64,
    converged: bool,
    branch: Option<String>,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    wrist_singular: bool,
    within_limits: bool,
}

#[derive(Serialize)]
struct IkOutput {
    solutions: Vec<SolutionOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unreachable: Option<String>,
}

/// Runs `ik`.
pub(crate) fn run(args: &IkArgs) -> CliResult<()> {
    let sel = args.robot.select()?;
    let chain = &sel.chain;
    let position = values::exactly::<3>("--position", &args.position)?;
    let rows = match &args.rotation {
        Some(text) => {
            let r = values::exactly::<9>("--rotation", text)?;
            [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]]
        }
        None => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let target = pose_from_rows(position, rows).map_err(|e| CliError::input(format!("--{e}")))?;
    let out = if args.all {
        closed_form(chain, &sel.label, &target)?
    } else {
        numerical(chain, &sel.label, &target, args)?
    };
    let failed = no_solution(&out);
    if args.json {
        crate::output::print_json(&out)?;
        return failed;
    }
    println!("robot   {} ({} DOF)", sel.label, chain.dof());
    if let Some(why) = &out.unreachable {
        println!("no solution: {why}");
    }
    for (i, s) in out.solutions.iter().enumerate() {
        println!(
            "{:>2}. q = [{}] deg",
            i + 1,
            crate::output::join(&s.q_deg, 3)
        );
        println!(
            "    branch {:<16} converged {:<3}  |dp| = {:.2e} m  |dR| = {:.2e} rad  within limits {}{}",
            s.branch.as_deref().unwrap_or("-"),
            if s.converged { "yes" } else { "no" },
            s.position_error_m,
            s.orientation_error_rad,
            if s.within_limits { "yes" } else { "no" },
            if s.wrist_singular { "  (wrist singular)" } else { "" }
        );
    }
    failed
}

/// Exit code 1 when no solution converged (the output above says why).
fn no_solution(out: &IkOutput) -> CliResult<()> {
    if out.solutions.iter().any(|s| s.converged) {
        return Ok(());
    }
    Err(CliError::failure(match &out.unreachable {
        Some(why) => format!("no solution: {why}"),
        None => "no solution: the solver did not converge within its tolerances".into(),
    }))
}

fn closed_form(chain: &Chain, label: &str, target: &Pose) -> CliResult<IkOutput> {
    let solver = UrSolver::new(chain).map_err(|e| {
        CliError::input(format!(
            "--all: {label}: {e}; closed-form IK covers the UR family only"
        ))
    })?;
    let res = solver.solve(target);
    let solutions = res
        .solutions
        .iter()
        .map(|s| {
            let (pe, oe) = ik::pose_error(target, &chain.fk(&s.q).expect("6 joints"));
            SolutionOut {
                q_deg: joints_to_cli(chain, &s.q),
                position_error_m: pe,
                orientation_error_rad: oe,
                converged: pe < 1e-9 && oe < 1e-9,
                branch: Some(s.branch.to_string()),
                wrist_singular: s.wrist_singular,
                within_limits: chain.within_limits(&s.q, 1e-9),
            }
        })
        .collect();
    Ok(IkOutput {
        solutions,
        unreachable: res.unreachable.map(|u| format!("{u:?}")),
    })
}

fn numerical(chain: &Chain, label: &str, target: &Pose, args: &IkArgs) -> CliResult<IkOutput> {
    let seed: Vec<f64> = match &args.seed {
        Some(text) => {
            let s = values::numbers("--seed", text)?;
            if s.len() != chain.dof() {
                return Err(CliError::input(format!(
                    "--seed: {label} has {} joints, got {} values",
                    chain.dof(),
                    s.len()
                )));
            }
            joints_from_cli(chain, &s)
        }
        None => {
            let mut z = vec![0.0; chain.dof()];
            chain.clamp_to_limits(&mut z);
            z
        }
    };
    let options = if args.position_only {
        IkOptions::position_only()
    } else {
        IkOptions::default()
    };
    let s = ik::solve(chain, target, &seed, &options)?;
    // Label a UR-family answer with the closed-form branch it coincides with.
    let branch = UrSolver::new(chain).ok().and_then(|solver| {
        solver
            .solve(target)
            .solutions
            .iter()
            .find(|c| {
                c.q.iter()
                    .zip(&s.q)
                    .all(|(a, b)| wrap_angle(a - b).abs() < 1e-4)
            })
            .map(|c| c.branch.to_string())
    });
    Ok(IkOutput {
        solutions: vec![SolutionOut {
            q_deg: joints_to_cli(chain, &s.q),
            position_error_m: s.position_error,
            orientation_error_rad: s.orientation_error,
            converged: s.converged,
            branch,
            wrist_singular: false,
            within_limits: chain.within_limits(&s.q, 1e-9),
        }],
        unreachable: None,
    })
}
