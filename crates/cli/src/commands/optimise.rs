//! `rehab-layout optimise`: the layout optimisation of a scenario (grid + Nelder–Mead).

use crate::error::{CliError, CliResult};
use crate::files::{check_output_dir, OutputDir};
use crate::plot::{heat_map_svg, MapPicture};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use optimiser::layout::scenario::Scenario;
use optimiser::layout::summary::LayoutSummary;
use optimiser::layout::{self, LayoutProblem, PlaneResult};
use optimiser::station::Objective;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// Options of `optimise`.
#[derive(Debug, Args)]
pub(crate) struct OptimiseArgs {
    /// Scenario file (TOML, see data/scenarios/README.md); default: the embedded thesis scenario.
    scenario: Option<PathBuf>,
    /// Override the patient's height (m).
    #[arg(long, allow_hyphen_values = true)]
    height: Option<f64>,
    /// Override the robot preset.
    #[arg(long)]
    robot: Option<String>,
    /// Override how the patient's IK is solved: thesis (the default: fmincon's active-set SQP
    /// from q0, as the thesis ran it) or reach (closes more poses).
    #[arg(long, value_parser = crate::values::named::<optimiser::station::HumanIkMethod>)]
    human_ik: Option<optimiser::station::HumanIkMethod>,
    /// Override the robot branch policy.
    #[arg(long, value_parser = crate::values::named::<optimiser::station::IkPolicy>)]
    ik_policy: Option<optimiser::station::IkPolicy>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Write summary.json, one CSV map per plane, SVG heat maps and station.mcap (the station
    /// at the first plane's first optimum, for Foxglove) into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs `optimise`.
pub(crate) fn run(args: &OptimiseArgs) -> CliResult<()> {
    let start = Instant::now();
    let scenario = crate::scenario::load_scenario(
        args.scenario.as_deref(),
        &crate::scenario::Overrides {
            height: args.height,
            robot: args.robot.as_deref(),
            human_ik: args.human_ik,
            ik_policy: args.ik_policy,
        },
    )?;
    if scenario.population.is_some() && args.height.is_some() {
        return Err(CliError::input(
            "--height: the scenario has a [population]; its patients are the heights",
        ));
    }
    let setup = scenario.layout_setup()?;
    let mut problem = scenario.layout_problem(&setup);
    // The plane CSVs carry every cell's smallest clearance: measured only when written.
    problem.clearance_figures = args.out.is_some();
    let pool = crate::threads::pool(args.threads)?;
    if let Some(dir) = &args.out {
        check_output_dir(dir)?;
    }
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(layout::progress_total(&problem) as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} evaluations, {elapsed}")
                .expect("valid template"),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let results = pool.install(|| layout::optimise_with_progress(&problem, &|| bar.inc(1)))?;
    bar.finish_and_clear();
    let elapsed = start.elapsed().as_secs_f64();
    let summary = pool.install(|| LayoutSummary::new(&scenario, &problem, &results, elapsed))?;
    if let Some(dir) = &args.out {
        write_outputs(dir, &summary, &results, &problem)?;
    }
    if args.json {
        return crate::output::print_json(&summary);
    }
    if let Some(path) = &scenario.robot.urdf {
        println!(
            "robot {} from {}: {}",
            problem.station.robot().name(),
            path.display(),
            ik_method(problem.station.robot())
        );
    }
    print_summary(
        &scenario,
        &summary,
        args.threads.unwrap_or_else(|| pool.current_num_threads()),
    );
    if let Some(dir) = &args.out {
        println!("wrote {}", dir.display());
    }
    Ok(())
}

/// How the station solves the robot's inverse kinematics, for a robot read from a URDF.
fn ik_method(robot: &kinematics::Chain) -> &'static str {
    match kinematics::ik::ur::UrSolver::new(robot) {
        Ok(s) if s.recognised_from_joints() => {
            "closed-form IK (its joints match a UR-family DH table)"
        }
        Ok(_) => "closed-form IK",
        Err(_) => "numerical IK (not a UR-family structure)",
    }
}

fn print_summary(scenario: &Scenario, s: &LayoutSummary<'_>, threads: usize) {
    if s.population.is_some() {
        println!(
            "scenario {}: a population (below), robot {}, patient IK {}, policy {}, convention {}",
            scenario.name,
            scenario.robot.preset,
            scenario.station.human_ik.as_str(),
            scenario.station.ik_policy.as_str(),
            scenario.station.convention.as_str()
        );
    } else {
        println!(
        "scenario {}: patient {:.2} m ({} arm), robot {}, patient IK {}, policy {}, convention {}",
        scenario.name,
        scenario.patient.height,
        scenario.patient.side.as_str(),
        scenario.robot.preset,
        scenario.station.human_ik.as_str(),
        scenario.station.ik_policy.as_str(),
        scenario.station.convention.as_str()
    );
    }
    println!("plane  z (m)     objective  grid optimum (x, y, z) m       I_av    refined optimum (x, y, z) m        I_av    evals");
    for p in &s.planes {
        for (name, g) in &p.grid {
            let r = p.refined.get(name);
            println!(
                "{:<5} {:>7.4}   {:<9}  ({:>6.3}, {:>6.3}, {:>7.4})   {:.4}   {}",
                p.name,
                p.z,
                name,
                g.base[0],
                g.base[1],
                g.base[2],
                g.value,
                r.map_or("-".to_string(), |r| format!(
                    "({:>7.4}, {:>7.4}, {:>7.4})   {:.4}   {}",
                    r.base[0],
                    r.base[1],
                    r.base[2],
                    r.value,
                    r.evaluations.unwrap_or(0)
                ))
            );
        }
    }
    if scenario.station.collision == optimiser::layout::scenario::CheckMode::Off {
        println!("collisions: not checked (station.collision = \"check\" measures the clearance)");
    }
    if scenario.station.collision == optimiser::layout::scenario::CheckMode::Check {
        println!(
            "collisions checked, margin {:.0} mm: feasible poses / smallest clearance at each optimum",
            scenario.station.clearance_m * 1000.0
        );
        for p in &s.planes {
            for (kind, map) in [("grid", &p.grid), ("refined", &p.refined)] {
                for (name, o) in map {
                    println!(
                        "{:<5} {:<9} {:<8} {:>2}/18 feasible, {} inside the margin, smallest clearance {}{}",
                        p.name,
                        name,
                        kind,
                        o.feasible_poses.unwrap_or(0),
                        o.infeasible_poses.unwrap_or(0),
                        o.min_clearance_m
                            .map_or("-".into(), |c| format!("{:.1} mm", c * 1000.0)),
                        o.nearest
                            .as_ref()
                            .map_or(String::new(), |[a, b]| format!(" ({a} / {b})"))
                    );
                }
            }
        }
        let optima = s
            .planes
            .iter()
            .flat_map(|p| p.grid.values().chain(p.refined.values()));
        if optima.clone().count() > 0 && optima.clone().all(|o| o.blocked_by_the_hand) {
            println!("note: {}", optimiser::station::report::HAND_NOTE);
        }
    }
    print_torques(scenario, s);
    if let Some(p) = &s.population {
        println!(
            "population of {} patients, aggregate {}; the base in the first patient's frame, each patient's exclusion zones held in their own. Each patient at the population's optimum (their own optimum by the same search; loss = own - here, negative only where the population's base beats the patient's own local optimum):",
            p.patients.len(),
            p.aggregate
        );
        for pat in &p.patients {
            let cells: Vec<String> = pat
                .results
                .iter()
                .map(|r| {
                    format!(
                        "{} {} {:.4} (own {:.4}, loss {:+.4})",
                        r.plane, r.objective, r.at_base, r.own_optimum, r.loss
                    )
                })
                .collect();
            println!("  {:<14} {}", pat.label, cells.join("; "));
        }
    }
    println!("elapsed {:.3} s on {threads} thread(s)", s.elapsed_s);
}

fn write_outputs(
    dir: &std::path::Path,
    summary: &LayoutSummary<'_>,
    results: &[PlaneResult],
    problem: &LayoutProblem<'_>,
) -> CliResult<()> {
    let mut out = OutputDir::create(dir)?;
    let json = crate::output::to_json(summary, "summary.json")?;
    out.write("summary.json", json.as_bytes())?;
    // The station at the first plane's first optimum, in 3-D (docs/scenes.md).
    if let Some(o) = results.first().and_then(|p| p.objectives.first()) {
        let best = o.refined.as_ref().unwrap_or(&o.grid);
        let base = kinematics::Vector3::from(best.base);
        let spec = summary.scenario.collision_spec()?;
        let (body, furniture) = crate::commands::scene::station_props(&spec, &base)?;
        let start_ns = crate::clock::now_ns()?;
        // The I_av maps of every plane, with their optima marked, then the station.
        let mut messages = optimiser::scene::map_grids(results, start_ns);
        messages.extend(optimiser::scene::station_scene(
            problem.station,
            &base,
            &body,
            &furniture,
            manipulability::EllipsoidKind::Velocity,
            start_ns,
        )?);
        let bytes = crate::commands::scene::messages_mcap(&messages)?;
        out.write("station.mcap", &bytes)?;
    }
    for p in results {
        let stem = file_stem(&p.map.plane.name);
        let name = format!("plane-{stem}.csv");
        let csv = p
            .map
            .to_csv()
            .map_err(|e| CliError::failure(format!("{name}: {e}; nothing written")))?;
        out.write(&name, csv.as_bytes())?;
        for (index, objective) in [
            ("velocity", Objective::Velocity),
            ("force", Objective::Force),
        ] {
            let opt = p.objective(objective);
            let picture = MapPicture {
                map: &p.map,
                index,
                title: format!(
                    "plane {} (z = {:.4} m): {index} I_av ({} names)",
                    p.map.plane.name,
                    p.map.plane.z,
                    problem.station.options().convention.as_str()
                ),
                exclusions: &problem.exclusions,
                grid_optimum: opt.map(|o| o.grid),
                refined_optimum: opt.and_then(|o| o.refined),
            };
            let svg = heat_map_svg(&picture).map_err(|e| {
                CliError::failure(format!("drawing plane {}: {e}", p.map.plane.name))
            })?;
            out.write(&format!("plane-{stem}-{index}.svg"), svg.as_bytes())?;
        }
    }
    out.publish()
}

fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The torque lines of the table: each optimum's smallest margin, where, and the poses lost.
fn print_torques(scenario: &Scenario, s: &LayoutSummary<'_>) {
    use optimiser::layout::scenario::CheckMode;
    if scenario.station.torque == CheckMode::Off {
        println!(
            "torques: not checked (station.torque = \"check\" holds them to the joints' limits)"
        );
        return;
    }
    let spec = scenario.load_spec();
    println!(
        "torques checked: robot, {} kg payload, {:.0} % of a {:.1} kg patient's arm, {:.0} N exercise force in the worst axis direction; smallest margin 1 - |tau|/tau_max at each optimum",
        spec.payload_kg,
        spec.limb_support * 100.0,
        spec.patient_mass_kg,
        spec.exercise_force_n
    );
    for p in &s.planes {
        for (kind, map) in [("grid", &p.grid), ("refined", &p.refined)] {
            for (name, o) in map {
                println!(
                    "{:<5} {:<9} {:<8} margin {} {}, {} pose(s) beyond a limit",
                    p.name,
                    name,
                    kind,
                    o.min_torque_margin
                        .map_or("-".into(), |m| format!("{m:.3}")),
                    o.torque_limited_by
                        .as_ref()
                        .map_or(String::new(), |[pose, joint]| format!(
                            "(pose {pose}, {joint})"
                        )),
                    o.torque_limited_poses.unwrap_or(0)
                );
            }
        }
    }
}
