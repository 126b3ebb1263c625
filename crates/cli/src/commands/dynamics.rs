//! `rehab-layout dynamics`: the joint torques of one state of a robot (RNEA), its gravity
//! torques, its mass matrix and the margins to its torque limits.

use crate::error::{CliError, CliResult};
use crate::output::{join, matrix_rows, print_matrix};
use crate::robot::{joints_from_cli, ChainArgs};
use crate::values;
use clap::Args;
use kinematics::dynamics::{TorqueMargin, Wrench, GRAVITY};
use kinematics::inertial::Inertial;
use kinematics::{preset, Chain, Vector3};
use serde::Serialize;

/// The preset `dynamics` uses without --robot.
const DEFAULT_ROBOT: &str = "ur5e";

/// Options of `dynamics`.
#[derive(Debug, Args)]
pub(crate) struct DynamicsArgs {
    #[command(flatten)]
    robot: ChainArgs,
    /// Joint positions, one per joint: degrees (revolute), metres (prismatic).
    #[arg(long, value_name = "D1,D2,...", allow_hyphen_values = true)]
    q: String,
    /// Joint rates: degrees/s (revolute), m/s (prismatic). Default: at rest.
    #[arg(long, value_name = "D1,D2,...", allow_hyphen_values = true)]
    qd: Option<String>,
    /// Joint accelerations: degrees/s² (revolute), m/s² (prismatic). Default: none.
    #[arg(long, value_name = "D1,D2,...", allow_hyphen_values = true)]
    qdd: Option<String>,
    /// The force (N) and optionally the moment (N m) the tool exerts on the environment, at
    /// the tool-frame origin, in world axes (it adds J^T w to the torques).
    #[arg(long, value_name = "FX,FY,FZ[,MX,MY,MZ]", allow_hyphen_values = true)]
    wrench: Option<String>,
    /// A point-mass payload at the tool: mass (kg) and optionally its centre X,Y,Z (m) in the
    /// tool frame (default the tool-frame origin); at most the preset's rated payload.
    #[arg(long, value_name = "KG[,CX,CY,CZ]", allow_hyphen_values = true)]
    payload: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct DynamicsOutput {
    robot: String,
    joints: Vec<String>,
    /// RNEA joint torques (N m; N for prismatic joints).
    tau_nm: Vec<f64>,
    /// Gravity torques g(q) with the payload.
    gravity_nm: Vec<f64>,
    /// M(q), n x n.
    mass_matrix: Vec<Vec<f64>>,
    /// Each joint's torque limit, where the robot gives one.
    tau_max_nm: Option<Vec<f64>>,
    /// 1 - |tau_i| / tau_max_i per joint.
    margin: Option<Vec<f64>>,
    /// The smallest margin and its joint.
    min_margin: Option<f64>,
    limiting_joint: Option<String>,
}

/// Joint values in the command line's units (degrees or metres, per time power), checked in
/// count, in the library's.
fn joint_vector(chain: &Chain, flag: &str, text: Option<&str>) -> CliResult<Vec<f64>> {
    let Some(text) = text else {
        return Ok(vec![0.0; chain.dof()]);
    };
    let v = values::numbers(flag, text)?;
    if v.len() != chain.dof() {
        return Err(CliError::input(format!(
            "{flag}: {} has {} joints, got {} values",
            chain.name(),
            chain.dof(),
            v.len()
        )));
    }
    Ok(joints_from_cli(chain, &v))
}

fn wrench(text: Option<&str>) -> CliResult<Wrench> {
    let Some(text) = text else {
        return Ok(Wrench::ZERO);
    };
    let v = values::numbers("--wrench", text)?;
    let moment = match v.len() {
        3 => Vector3::zeros(),
        6 => Vector3::new(v[3], v[4], v[5]),
        n => {
            return Err(CliError::input(format!(
                "--wrench: {n} values; give FX,FY,FZ or FX,FY,FZ,MX,MY,MZ"
            )))
        }
    };
    Ok(Wrench {
        force: Vector3::new(v[0], v[1], v[2]),
        moment,
    })
}

/// The payload flag as a point mass, checked against the robot's rated payload.
pub(crate) fn payload(text: &str, rated_kg: Option<f64>) -> CliResult<Inertial> {
    let v = values::numbers("--payload", text)?;
    let (mass, com) = match v.len() {
        1 => (v[0], Vector3::zeros()),
        4 => (v[0], Vector3::new(v[1], v[2], v[3])),
        n => {
            return Err(CliError::input(format!(
                "--payload: {n} values; give KG or KG,CX,CY,CZ"
            )))
        }
    };
    if mass < 0.0 {
        return Err(CliError::input(format!(
            "--payload: mass {mass} kg is negative"
        )));
    }
    if let Some(rated) = rated_kg.filter(|r| mass > *r) {
        return Err(CliError::input(format!(
            "--payload: {mass} kg is beyond the robot's rated payload of {rated} kg"
        )));
    }
    Ok(Inertial::point(mass, com))
}

/// The rated payload of the preset chosen (none for a URDF chain).
fn rated_payload(args: &ChainArgs) -> CliResult<Option<f64>> {
    if args.urdf.is_some() {
        return Ok(None);
    }
    Ok(preset::get(args.preset_name(DEFAULT_ROBOT))
        .map(|p| p.rated_payload_kg)
        .unwrap_or(None))
}

/// Runs `dynamics`.
pub(crate) fn run(args: &DynamicsArgs) -> CliResult<()> {
    let mut chain = args.robot.chain(DEFAULT_ROBOT)?;
    let label = match &args.robot.urdf {
        Some(path) => path.display().to_string(),
        None => args.robot.preset_name(DEFAULT_ROBOT).to_string(),
    };
    if chain.inertials().is_none() {
        return Err(kinematics::Error::MissingInertials {
            robot: label.clone(),
        }
        .into());
    }
    let q = joint_vector(&chain, "--q", Some(&args.q))?;
    let qd = joint_vector(&chain, "--qd", args.qd.as_deref())?;
    let qdd = joint_vector(&chain, "--qdd", args.qdd.as_deref())?;
    let w = wrench(args.wrench.as_deref())?;
    if let Some(text) = &args.payload {
        chain.set_payload(payload(text, rated_payload(&args.robot)?)?);
    }
    let tau = chain.inverse_dynamics(&q, &qd, &qdd, &GRAVITY, &w)?;
    let gravity = chain.gravity_torques(&q, &GRAVITY)?;
    let m = chain.mass_matrix(&q)?;
    let limits = chain.torque_limits().ok();
    let margin = limits.as_ref().map(|l| {
        tau.iter()
            .zip(l)
            .map(|(t, l)| 1.0 - t.abs() / l)
            .collect::<Vec<_>>()
    });
    let worst = limits.as_ref().and_then(|l| TorqueMargin::of(&tau, l));
    let names: Vec<String> = chain.joints().iter().map(|j| j.name.clone()).collect();
    let out = DynamicsOutput {
        robot: label,
        joints: names.clone(),
        tau_nm: tau,
        gravity_nm: gravity,
        mass_matrix: matrix_rows(&m),
        tau_max_nm: limits,
        margin,
        min_margin: worst.map(|w| w.margin),
        limiting_joint: worst.map(|w| names[w.joint].clone()),
    };
    if args.json {
        return crate::output::print_json(&out);
    }
    println!("robot      {} ({} DOF)", out.robot, chain.dof());
    println!("q (deg)    {}", join(&values::numbers("--q", &args.q)?, 3));
    let p = chain.payload();
    if p.mass > 0.0 {
        println!(
            "payload    {} kg at ({}) m in the tool frame",
            p.mass,
            join(p.com.as_slice(), 3)
        );
    }
    println!("gravity    9.81 m/s² along −z of the world frame");
    let width = out.joints.iter().map(|n| n.len()).max().unwrap_or(0).max(5);
    println!(
        "{:<width$} {:>11} {:>11} {:>9} {:>8}",
        "joint", "tau (N m)", "g(q) (N m)", "max", "margin"
    );
    for (i, name) in out.joints.iter().enumerate() {
        let max = out
            .tau_max_nm
            .as_ref()
            .map_or("-".to_string(), |l| format!("{:.1}", l[i]));
        let margin = out
            .margin
            .as_ref()
            .map_or("-".to_string(), |m| format!("{:.3}", m[i]));
        println!(
            "{name:<width$} {:>11.4} {:>11.4} {max:>9} {margin:>8}",
            out.tau_nm[i], out.gravity_nm[i]
        );
    }
    if let (Some(m), Some(j)) = (out.min_margin, &out.limiting_joint) {
        let verdict = if m >= 0.0 {
            "within the limits"
        } else {
            "BEYOND a limit"
        };
        println!("min margin {m:.3} at {j} ({verdict})");
    } else {
        println!("min margin - (the robot gives no torque limit for every joint)");
    }
    println!("mass matrix M(q) (kg m²)");
    print_matrix(&out.mass_matrix, 5);
    Ok(())
}
