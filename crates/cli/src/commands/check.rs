//! `rehab-layout check`: a fixed station against its quality bar, for CI (docs/ci.md).
//!
//! The station file is a scenario with a `[check]` section: the base, the patients (default:
//! the scenario's), and thresholds. Every patient is evaluated at the base; each patient ×
//! criterion is one test case. Exit 0 when all pass, 1 when one fails, 2 for bad input.

use crate::error::{CliError, CliResult};
use clap::Args;
use kinematics::Vector3;
use optimiser::layout::scenario::{CheckMode, Scenario};
use serde::Serialize;
use std::path::PathBuf;

/// Options of `check`.
#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// The station file: a scenario with a `[check]` section (docs/ci.md).
    station: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write a JUnit XML report here (one test case per patient and criterion).
    #[arg(long, value_name = "FILE.xml")]
    junit: Option<PathBuf>,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
}

/// One patient × criterion.
#[derive(Debug, Serialize)]
struct Verdict {
    patient: String,
    criterion: String,
    value: Option<f64>,
    threshold: f64,
    pass: bool,
    detail: String,
}

#[derive(Serialize)]
struct CheckOut {
    station: String,
    base: [f64; 3],
    /// How the patients' IK was solved (`thesis` or `reach`).
    human_ik: &'static str,
    /// The robot's branch policy.
    ik_policy: &'static str,
    pass: bool,
    failures: usize,
    verdicts: Vec<Verdict>,
    elapsed_s: f64,
}

/// Runs `check`.
pub(crate) fn run(args: &CheckArgs) -> CliResult<()> {
    let start = std::time::Instant::now();
    let scenario = Scenario::from_file(&args.station)?;
    let name = args.station.display().to_string();
    let spec = scenario.check.clone().ok_or_else(|| {
        CliError::input(format!(
            "{name}: no [check] section (base and thresholds, docs/ci.md)"
        ))
    })?;
    if let Some(path) = &args.junit {
        crate::files::check_output_file(path)?;
    }
    let pool = crate::threads::pool(args.threads)?;
    let patients = if spec.patients.is_empty() {
        vec![scenario.patient.clone()]
    } else {
        spec.patients.clone()
    };
    let base = Vector3::from(spec.base);
    let mut verdicts = Vec::new();
    for p in &patients {
        let mut s = scenario.clone();
        s.patient = p.clone();
        if let Some(m) = spec.min_clearance_m {
            s.station.collision = CheckMode::Check;
            s.station.clearance_m = m;
        }
        if spec.min_torque_margin.is_some() {
            s.station.torque = CheckMode::Check;
        }
        let label = match p.arm_lengths {
            Some([a, f, h]) => format!("arm {a}/{f}/{h} m, {}", p.side.as_str()),
            None => format!("{:.2} m, {}", p.height, p.side.as_str()),
        };
        let station = s
            .station()
            .map_err(|e| CliError::input(format!("{name}: patient {label}: {e}")))?;
        let e = pool
            .install(|| station.evaluate(&base))
            .map_err(|e| CliError::input(format!("{name}: {e}")))?;
        let mut add = |criterion: String, value: Option<f64>, threshold: f64, detail: String| {
            verdicts.push(Verdict {
                patient: label.clone(),
                pass: value.is_some_and(|v| v >= threshold),
                criterion,
                value,
                threshold,
                detail,
            });
        };
        if let Some(t) = spec.min_index {
            add(
                "velocity I_av".into(),
                Some(e.scores.velocity),
                t,
                format!("velocity I_av {:.4}", e.scores.velocity),
            );
            add(
                "force I_av".into(),
                Some(e.scores.force),
                t,
                format!("force I_av {:.4}", e.scores.force),
            );
        }
        let closed = e.poses.iter().filter(|p| p.closed).count();
        if let Some(t) = spec.min_closed_fraction {
            add(
                "closed fraction".into(),
                Some(closed as f64 / e.poses.len() as f64),
                t,
                format!("{closed} of {} poses closed", e.poses.len()),
            );
        }
        if let Some(t) = spec.min_clearance_m {
            let nearest = e.nearest().map(|(p, c)| (p.label, c));
            let self_hit = e
                .poses
                .iter()
                .filter_map(|p| p.clearance.as_ref().and_then(|c| c.self_collision.clone()))
                .next();
            let value = match (&nearest, &self_hit) {
                (_, Some(_)) => Some(0.0),
                (Some((_, c)), None) => Some(c.clearance_m),
                (None, None) => None,
            };
            let detail = match (&nearest, &self_hit) {
                (_, Some((a, b))) => format!("the robot overlaps itself ({a} / {b})"),
                (Some((pose, c)), None) => format!(
                    "smallest clearance {:.1} mm at pose {pose} ({} / {})",
                    c.clearance_m * 1000.0,
                    c.robot,
                    c.other
                ),
                (None, None) => "no pose closes".into(),
            };
            add("clearance".into(), value, t, detail);
        }
        if let Some(t) = spec.min_torque_margin {
            let least = e.least_torque_margin();
            let detail = match least {
                Some((pose, v)) => format!(
                    "smallest torque margin {:.3} at pose {} ({}), {} pose(s) beyond a limit",
                    v.margin,
                    pose.label,
                    v.limiting_joint,
                    e.torque_limited_poses()
                ),
                None => "no pose closes".into(),
            };
            add(
                "torque margin".into(),
                least.map(|(_, v)| v.margin),
                t,
                detail,
            );
        }
    }
    let failures = verdicts.iter().filter(|v| !v.pass).count();
    let out = CheckOut {
        station: name.clone(),
        base: spec.base,
        human_ik: scenario.station.human_ik.as_str(),
        ik_policy: scenario.station.ik_policy.as_str(),
        pass: failures == 0,
        failures,
        verdicts,
        elapsed_s: start.elapsed().as_secs_f64(),
    };
    if let Some(path) = &args.junit {
        crate::files::write_atomic(path, junit(&out).as_bytes())?;
    }
    if args.json {
        crate::output::print_json(&out)?;
    } else {
        println!(
            "station {} at base ({:.4}, {:.4}, {:.4}) m, patient IK {}, policy {}",
            name, spec.base[0], spec.base[1], spec.base[2], out.human_ik, out.ik_policy
        );
        for v in &out.verdicts {
            println!(
                "{:<4}  {:<24}  {:<16} >= {:<8}  {}",
                if v.pass { "pass" } else { "FAIL" },
                v.patient,
                v.criterion,
                v.threshold,
                v.detail
            );
        }
        println!(
            "{} of {} checks pass",
            out.verdicts.len() - failures,
            out.verdicts.len()
        );
    }
    if failures > 0 {
        return Err(CliError::failure(format!(
            "{failures} of {} checks fail",
            out.verdicts.len()
        )));
    }
    Ok(())
}

/// XML text with the five special characters escaped.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The JUnit XML report: one suite for the station, one test case per patient × criterion.
fn junit(out: &CheckOut) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<testsuites name=\"rehab-layout check\" tests=\"{}\" failures=\"{}\" time=\"{:.3}\">\n",
        out.verdicts.len(),
        out.failures,
        out.elapsed_s
    ));
    x.push_str(&format!(
        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\">\n",
        xml(&out.station),
        out.verdicts.len(),
        out.failures
    ));
    for v in &out.verdicts {
        x.push_str(&format!(
            "    <testcase classname=\"{}\" name=\"{}\"",
            xml(&format!("{} patient {}", out.station, v.patient)),
            xml(&format!("{} >= {}", v.criterion, v.threshold))
        ));
        if v.pass {
            x.push_str(&format!(
                "><system-out>{}</system-out></testcase>\n",
                xml(&v.detail)
            ));
        } else {
            x.push_str(&format!(
                ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                xml(&format!(
                    "{} below {}",
                    v.value.map_or("no value".into(), |v| format!("{v:.4}")),
                    v.threshold
                )),
                xml(&v.detail)
            ));
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}
