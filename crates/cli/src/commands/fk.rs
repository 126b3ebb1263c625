//! `rehab-layout fk`: forward kinematics (and the Jacobian) of one configuration.

use crate::error::{CliError, CliResult};
use crate::output::{matrix_rows, print_matrix};
use crate::robot::{joints_from_cli, RobotArgs};
use crate::values;
use clap::Args;
use kinematics::JointKind;
use serde::Serialize;

/// Options of `fk`.
#[derive(Debug, Args)]
pub(crate) struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Joint values, comma-separated, one per joint: degrees (revolute), metres (prismatic).
    #[arg(long, value_name = "D1,D2,...", allow_hyphen_values = true)]
    q: String,
    /// Also print the world-frame geometric Jacobian (6 × n, linear rows first).
    #[arg(long)]
    jacobian: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct FkOutput {
    position: [f64; 3],
    rotation: Vec<Vec<f64>>,
    within_limits: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    jacobian: Option<Vec<Vec<f64>>>,
}

/// Runs `fk`.
pub(crate) fn run(args: &FkArgs) -> CliResult<()> {
    let sel = args.robot.select()?;
    let chain = &sel.chain;
    let q_deg = values::numbers("--q", &args.q)?;
    if q_deg.len() != chain.dof() {
        return Err(CliError::input(format!(
            "--q: {} has {} joints, got {} values",
            sel.label,
            chain.dof(),
            q_deg.len()
        )));
    }
    let q = joints_from_cli(chain, &q_deg);
    if sel.human {
        if let Some((j, v)) = chain
            .joints()
            .iter()
            .zip(&q)
            .find(|(j, v)| !j.within_limits(**v, 1e-9))
        {
            let l = j
                .limits
                .map_or((f64::NAN, f64::NAN), |l| (l.lower, l.upper));
            return Err(CliError::input(format!(
                "--q: {} = {:.3}° is outside the arm's joint limits [{:.3}°, {:.3}°]",
                j.name,
                v.to_degrees(),
                l.0.to_degrees(),
                l.1.to_degrees()
            )));
        }
    }
    let pose = chain.fk(&q)?;
    let out = FkOutput {
        position: pose.translation.vector.into(),
        rotation: matrix_rows(&pose.rotation.into_inner()),
        within_limits: chain.within_limits(&q, 1e-9),
        jacobian: if args.jacobian {
            Some(matrix_rows(&chain.jacobian(&q)?))
        } else {
            None
        },
    };
    if args.json {
        return crate::output::print_json(&out);
    }
    println!("robot      {} ({} DOF)", sel.label, chain.dof());
    println!("q (deg)    {}", crate::output::join(&q_deg, 3));
    let p = out.position;
    println!(
        "position   x = {:.6} m, y = {:.6} m, z = {:.6} m",
        p[0], p[1], p[2]
    );
    println!("rotation");
    print_matrix(&out.rotation, 6);
    println!(
        "within joint limits: {}",
        if out.within_limits { "yes" } else { "no" }
    );
    for (j, v) in chain.joints().iter().zip(&q) {
        if let (false, Some(l)) = (j.within_limits(*v, 1e-9), j.limits) {
            let show = |x: f64| joints_to_cli_one(j.kind, x);
            println!(
                "  {} = {:.3} outside [{:.3}, {:.3}] ({})",
                j.name,
                show(*v),
                show(l.lower),
                show(l.upper),
                unit_of(j.kind)
            );
        }
    }
    if let Some(jac) = &out.jacobian {
        println!("jacobian (world frame; rows vx vy vz wx wy wz; m/rad and rad/rad)");
        print_matrix(jac, 5);
    }
    Ok(())
}

fn joints_to_cli_one(kind: JointKind, v: f64) -> f64 {
    match kind {
        JointKind::Revolute => v.to_degrees(),
        JointKind::Prismatic => v,
    }
}

fn unit_of(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "degrees",
        JointKind::Prismatic => "metres",
    }
}
