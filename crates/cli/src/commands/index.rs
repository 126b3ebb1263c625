//! `rehab-layout index`: the layout quality I_av of one robot base position.

use crate::error::{CliError, CliResult};
use crate::robot::{load_preset, PatientArgs};
use crate::values;
use clap::Args;
use kinematics::Vector3;
use manipulability::Convention;
use optimiser::collision::PatientBody;
use optimiser::layout::scenario::CheckMode;
use optimiser::station::report::StationReport;
use optimiser::station::{postures, HumanIkMethod, IkPolicy, Station, StationOptions};
use std::path::PathBuf;

/// Options of `index`.
#[derive(Debug, Args)]
pub(crate) struct IndexArgs {
    /// Robot base position X,Y,Z in metres (patient frame).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    base: String,
    #[command(flatten)]
    patient: PatientArgs,
    /// Robot preset or URDF file: any arm of 6 joints or more (ur5e-thesis, ur5e, panda, …;
    /// `nearest` needs a UR-family arm).
    #[arg(long, default_value = "ur5e-thesis")]
    robot: String,
    /// The seeded policy's start, one angle per robot joint (degrees); default: q0_ur for a
    /// 6-joint arm, the middle of the joint ranges for others.
    #[arg(long, value_name = "Q1,..,QN", allow_hyphen_values = true)]
    robot_seed: Option<String>,
    /// Arm postures for the 18 cloud points from a CSV file (label,q1..q7 in degrees),
    /// for example data/thesis/table12.csv; default: solve the patient's IK.
    #[arg(long, value_name = "FILE.csv")]
    human_q: Option<PathBuf>,
    /// How the patient's IK is solved (docs/models.md §5.1): thesis (fmincon's active-set SQP
    /// from q0, as the thesis ran it) or reach (quasi-Newton and Levenberg–Marquardt with retries:
    /// closes more poses). Ignored with --human-q.
    #[arg(long, value_parser = values::named::<HumanIkMethod>, default_value = "thesis")]
    human_ik: HumanIkMethod,
    /// Robot branch policy (docs/models.md §5.3): seeded (the thesis's local solve from
    /// q0_ur = [0,-90,0,0,-90,0] deg, fminunc-like; bounded numerical IK from the seed for a
    /// 7-joint arm), nearest (the closed-form branch nearest q0_ur), best (the branch, or for a
    /// 7-joint arm the posture over its self-motion, that maximises the pose's mean index),
    /// limits (best within the joint limits).
    #[arg(long, value_parser = values::named::<IkPolicy>, default_value = "seeded")]
    ik_policy: IkPolicy,
    /// Ellipsoid names (docs/models.md §6): thesis (velocity semi-axes 1/sqrt(mu), force
    /// sqrt(mu)) or textbook (Yoshikawa's: velocity sqrt(mu), force 1/sqrt(mu)).
    #[arg(long, value_parser = values::named::<Convention>, default_value = "thesis")]
    convention: Convention,
    /// Check collisions (docs/models.md §10): off, or check the robot against the seated
    /// patient and itself at every closed pose (an infeasible pose scores 0).
    #[arg(long, value_parser = values::named::<CheckMode>, default_value = "off")]
    collision: CheckMode,
    /// Length of the straight handle on the flange the patient holds (m; 0: the grip at the
    /// flange, as in the thesis).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    handle: f64,
    /// Furniture for --collision check: a TOML file of `[[obstacle]]` entries in the scenario
    /// format (patient frame, or `frame = "base"`).
    #[arg(long, value_name = "FILE.toml")]
    obstacles: Option<PathBuf>,
    /// Clearance margin for --collision check (m).
    #[arg(long, default_value_t = optimiser::collision::DEFAULT_CLEARANCE_M, allow_hyphen_values = true)]
    clearance: f64,
    /// Check joint torques (docs/loads.md): off, or hold the robot's torques — its weight, the
    /// patient's arm, the exercise force in its worst axis direction — to the joints' limits
    /// at every closed pose (a pose beyond a limit scores 0).
    #[arg(long, value_parser = values::named::<CheckMode>, default_value = "off")]
    torque: CheckMode,
    /// The patient's body mass for --torque check (kg, 20–300; default 22 h²).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    patient_mass: Option<f64>,
    /// The share of the arm's weight the robot carries, for --torque check (0–1).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    limb_support: f64,
    /// The exercise force the robot exerts on the hand, for --torque check (N).
    #[arg(long, default_value_t = optimiser::loads::DEFAULT_EXERCISE_FORCE_N, allow_hyphen_values = true)]
    exercise_force: f64,
    /// A point-mass payload at the tool for --torque check: mass (kg) and optionally its centre
    /// X,Y,Z in the tool frame (m).
    #[arg(long, value_name = "KG[,CX,CY,CZ]", allow_hyphen_values = true)]
    payload: Option<String>,
    /// Joint torque limits for --torque check (N m, one per joint, at most the datasheet's).
    #[arg(long, value_name = "T1,..,TN", allow_hyphen_values = true)]
    torque_limit: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The loads of `--torque check` from the flags.
fn load_spec(args: &IndexArgs) -> CliResult<optimiser::loads::LoadSpec> {
    let mut spec = optimiser::loads::LoadSpec::for_height(args.patient.height);
    if let Some(m) = args.patient_mass {
        spec.patient_mass_kg = m;
    }
    spec.limb_support = args.limb_support;
    spec.exercise_force_n = args.exercise_force;
    if let Some(text) = &args.payload {
        let p = crate::commands::dynamics::payload(text, None)?;
        spec.payload_kg = p.mass;
        spec.payload_com_m = p.com.into();
    }
    if let Some(text) = &args.torque_limit {
        spec.torque_limit_nm = Some(values::numbers("--torque-limit", text)?);
    }
    Ok(spec)
}

/// A loads error under the flag that set the field.
fn as_torque_flag(e: &optimiser::Error) -> CliError {
    let text = e.to_string();
    let flag = [
        ("patient.mass_kg", "--patient-mass"),
        ("station.limb_support", "--limb-support"),
        ("station.exercise_force_n", "--exercise-force"),
        ("station.payload", "--payload"),
        ("station.torque_limit_nm", "--torque-limit"),
    ]
    .iter()
    .find(|(field, _)| text.contains(field))
    .map_or("--torque", |(_, flag)| flag);
    CliError::input(format!("{flag}: {text}"))
}

/// The obstacles of an `--obstacles` file (none without one); its margin comes from
/// `--clearance`.
fn read_obstacles(
    path: Option<&std::path::Path>,
) -> CliResult<Vec<optimiser::collision::Obstacle>> {
    let Some(path) = path else {
        return Ok(Vec::new());
    };
    let name = path.display().to_string();
    let file = crate::obstacles::read(path)?;
    if file.clearance_m.is_some() {
        return Err(CliError::input(format!(
            "{name}: clearance_m: index takes the margin from --clearance"
        )));
    }
    file.obstacle
        .iter()
        .enumerate()
        .map(|(i, o)| {
            optimiser::collision::Obstacle::from_spec(o, i)
                .map_err(|e| CliError::input(format!("{name}: {e}")))
        })
        .collect()
}

/// Runs `index`.
pub(crate) fn run(args: &IndexArgs) -> CliResult<()> {
    let [x, y, z] = values::exactly::<3>("--base", &args.base)?;
    let arm = args.patient.arm()?;
    let robot = optimiser::collision::with_handle(load_preset(&args.robot)?, args.handle)
        .map_err(|e| CliError::input(format!("--handle: {e}")))?;
    let robot_seed = match &args.robot_seed {
        Some(text) => {
            let seed = values::numbers("--robot-seed", text)?;
            if seed.len() != robot.dof() {
                return Err(CliError::input(format!(
                    "--robot-seed: {} values for '{}', which has {} joints",
                    seed.len(),
                    args.robot,
                    robot.dof()
                )));
            }
            Some(seed.into_iter().map(f64::to_radians).collect())
        }
        None => None,
    };
    let options = StationOptions {
        human_ik: args.human_ik,
        robot_seed,
        ..StationOptions::default()
            .with_policy(args.ik_policy)
            .with_convention(args.convention)
    };
    let station = match &args.human_q {
        Some(path) => {
            let q = postures::read_csv(path, &arm.chain()?)?;
            Station::with_postures(&arm, &q, robot, options.clone())
        }
        None => Station::new(&arm, robot, options.clone()),
    }?;
    let checked = args.collision == CheckMode::Check;
    let station = if checked {
        let spec = optimiser::collision::CollisionSpec {
            body: Some(PatientBody::seated(
                args.patient.height,
                &arm.lengths,
                arm.side,
            )),
            obstacles: read_obstacles(args.obstacles.as_deref())?,
            clearance_m: args.clearance,
        };
        station
            .with_collisions(&spec)
            .map_err(|e| CliError::input(format!("--collision: {e}")))?
    } else {
        station
    };
    let station = if args.torque == CheckMode::Check {
        let rated = kinematics::preset::get(&args.robot)
            .ok()
            .and_then(|p| p.rated_payload_kg);
        station
            .with_torques(&arm, rated, &load_spec(args)?)
            .map_err(|e| as_torque_flag(&e))?
    } else {
        station
    };
    let torques = args.torque == CheckMode::Check;
    let base = Vector3::new(x, y, z);
    let eval = station.evaluate(&base)?;
    let out = StationReport::new(&station, &eval, &base, args.human_q.is_some());
    if args.json {
        return crate::output::print_json(&out);
    }
    println!(
        "station: {} at base ({x:.4}, {y:.4}, {z:.4}) m; patient {} arm {:.4}/{:.4}/{:.4} m; patient IK {}; policy {}; convention {}",
        args.robot,
        arm.side.as_str(),
        arm.lengths.arm(),
        arm.lengths.forearm(),
        arm.lengths.hand(),
        out.human_ik,
        out.ik_policy,
        out.convention
    );
    if checked {
        println!("pose  closed  gap (mm)  branch             velocity   force  feasible  clearance (mm)  nearest pair");
    } else {
        println!("pose  closed  gap (mm)  branch             velocity   force");
    }
    for p in &out.poses {
        let mut line = format!(
            "{:<4}  {:<6}  {:>8.2}  {:<17}  {:>8.4}  {:>6.4}",
            p.label,
            if p.closed { "yes" } else { "no" },
            p.gap_m * 1000.0,
            match (&p.branch, p.arm_angle_deg) {
                (Some(b), _) => b.clone(),
                (None, Some(psi)) => format!("arm angle {psi:.1}°"),
                (None, None) => "-".into(),
            },
            p.velocity,
            p.force
        );
        if torques {
            line.push_str(&match &p.torque {
                Some(t) => format!("  torque margin {:>6.3} ({})", t.margin, t.limiting_joint),
                None => "  torque margin      -".into(),
            });
        }
        if checked {
            let pair = match (&p.nearest, &p.self_collision) {
                (_, Some([a, b])) => format!("self: {a} / {b}"),
                (Some([a, b]), None) => format!("{a} / {b}"),
                _ => "-".into(),
            };
            line.push_str(&format!(
                "  {:<8}  {:>14}  {pair}",
                match p.feasible {
                    Some(true) => "yes",
                    Some(false) => "no",
                    None => "-",
                },
                p.clearance_m
                    .map_or("-".into(), |c| format!("{:.1}", c * 1000.0)),
            ));
        }
        println!("{line}");
    }
    if !checked {
        println!("collisions: not checked (--collision check measures each pose's clearance)");
    }
    if let (Some(n), Some(m)) = (out.feasible_poses, out.clearance_margin_m) {
        println!(
            "collisions: {n} of {} closed poses keep the {:.0} mm margin; smallest clearance {}",
            out.poses.iter().filter(|p| p.closed).count(),
            m * 1000.0,
            out.min_clearance_m
                .map_or("-".into(), |c| format!("{:.1} mm", c * 1000.0))
        );
    }
    if let (true, Some(m)) = (torques, out.min_torque_margin) {
        let beyond = eval.torque_limited_poses();
        println!(
            "torques: smallest margin {m:.3} over the closed poses; {beyond} pose(s) beyond a limit (scored 0)"
        );
    }
    if let Some(note) = &out.note {
        println!("note: {note}");
    }
    println!(
        "I_av  velocity {:.4}  force {:.4}  ({} ellipsoid names)",
        out.velocity, out.force, out.convention
    );
    Ok(())
}
