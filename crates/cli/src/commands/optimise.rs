//! `rehab-layout optimise`: the layout optimisation of a scenario (grid + Nelder–Mead).

use crate::error::{CliError, CliResult};
use crate::files::{check_output_dir, OutputDir};
use crate::plot::{heat_map_svg, MapPicture};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use optimiser::layout::scenario::Scenario;
use optimiser::layout::{self, LayoutProblem, Optimum, PlaneResult};
use optimiser::station::{Objective, Station};
use serde::Serialize;
use std::collections::BTreeMap;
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

#[derive(Serialize)]
struct OptimumOut {
    base: [f64; 3],
    value: f64,
    velocity: f64,
    force: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    evaluations: Option<usize>,
    /// Closed poses that keep the clearance margin, when collisions are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    feasible_poses: Option<usize>,
    /// Closed poses inside the margin (scored 0), when collisions are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    infeasible_poses: Option<usize>,
    /// The smallest clearance over the closed poses (m), when collisions are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    min_clearance_m: Option<f64>,
    /// The nearest pair at the pose of the smallest clearance.
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest: Option<[String; 2]>,
    /// Every closed pose lost to the patient's hand (the handle's length is the fix).
    #[serde(skip)]
    blocked_by_the_hand: bool,
    /// The smallest torque margin over the closed poses, when torques are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    min_torque_margin: Option<f64>,
    /// The pose and the joint with that margin.
    #[serde(skip_serializing_if = "Option::is_none")]
    torque_limited_by: Option<[String; 2]>,
    /// Closed poses beyond a torque limit (scored 0), when torques are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    torque_limited_poses: Option<usize>,
}

impl OptimumOut {
    /// The optimum, with its feasibility figures when `station` checks collisions.
    fn new(o: &Optimum, station: &Station) -> CliResult<Self> {
        let mut out = Self {
            base: o.base,
            value: o.value,
            velocity: o.scores.velocity,
            force: o.scores.force,
            evaluations: o.evaluations,
            feasible_poses: None,
            infeasible_poses: None,
            min_clearance_m: None,
            nearest: None,
            blocked_by_the_hand: false,
            min_torque_margin: None,
            torque_limited_by: None,
            torque_limited_poses: None,
        };
        if station.collisions().is_none() && station.torques().is_none() {
            return Ok(out);
        }
        let e = station
            .evaluate(&kinematics::Vector3::from(o.base))
            .map_err(|e| CliError::failure(e.to_string()))?;
        if station.torques().is_some() {
            out.min_torque_margin = e.least_torque_margin().map(|(_, t)| t.margin);
            out.torque_limited_by = e
                .least_torque_margin()
                .map(|(p, t)| [p.label.to_string(), t.limiting_joint.clone()]);
            out.torque_limited_poses = Some(e.torque_limited_poses());
        }
        if station.collisions().is_some() {
            out.feasible_poses = Some(e.feasible_poses());
            out.infeasible_poses = Some(e.infeasible_poses());
            out.min_clearance_m = e.min_clearance();
            out.nearest = e.nearest().map(|(_, c)| [c.robot.clone(), c.other.clone()]);
            out.blocked_by_the_hand = e.every_pose_blocked_by_the_hand();
        }
        Ok(out)
    }
}

#[derive(Serialize)]
struct PlaneOut {
    name: String,
    z: f64,
    grid: BTreeMap<String, OptimumOut>,
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    refined: BTreeMap<String, OptimumOut>,
}

#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a Scenario,
    planes: Vec<PlaneOut>,
    /// With a `[population]`: every patient at each chosen base, against their own optimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    population: Option<PopulationOut>,
    elapsed_s: f64,
}

#[derive(Serialize)]
struct PopulationOut {
    aggregate: optimiser::layout::population::Aggregate,
    patients: Vec<PatientOut>,
}

#[derive(Serialize)]
struct PatientOut {
    label: String,
    /// Where this patient's shoulder is relative to the reference's (m).
    offset: [f64; 3],
    /// Per plane and objective: the patient's value at the population's base, their own
    /// optimum on that plane, and the loss (own − at the base).
    results: Vec<PatientResult>,
}

#[derive(Serialize)]
struct PatientResult {
    plane: String,
    objective: String,
    at_base: f64,
    own_optimum: f64,
    loss: f64,
}

/// Every patient's value at the population's optima, and their own optimum (one layout
/// optimisation per patient).
fn population_out(
    pop: &optimiser::layout::population::Population,
    problem: &LayoutProblem<'_>,
    results: &[PlaneResult],
) -> CliResult<PopulationOut> {
    let mut patients = Vec::with_capacity(pop.members.len());
    for m in &pop.members {
        let own_problem = LayoutProblem {
            station: &m.station,
            population: None,
            planes: problem.planes.clone(),
            grid: problem.grid,
            exclusions: problem.exclusions.clone(),
            objectives: problem.objectives.clone(),
            refine: problem.refine,
            clearance_figures: false,
        };
        let own = layout::optimise(&own_problem).map_err(|e| CliError::failure(e.to_string()))?;
        let mut rows = Vec::new();
        for (p, mine) in results.iter().zip(&own) {
            for (o, mo) in p.objectives.iter().zip(&mine.objectives) {
                let best = o.refined.as_ref().unwrap_or(&o.grid);
                let base = kinematics::Vector3::from(best.base) - m.offset;
                let s = m
                    .station
                    .scores(&base)
                    .map_err(|e| CliError::failure(e.to_string()))?;
                let at_base = o.objective.of(s.velocity, s.force);
                let own_optimum = mo.refined.as_ref().unwrap_or(&mo.grid).value;
                rows.push(PatientResult {
                    plane: p.map.plane.name.clone(),
                    objective: o.name.clone(),
                    at_base,
                    own_optimum,
                    loss: own_optimum - at_base,
                });
            }
        }
        patients.push(PatientOut {
            label: m.label.clone(),
            offset: [m.offset.x, m.offset.y, m.offset.z],
            results: rows,
        });
    }
    Ok(PopulationOut {
        aggregate: pop.aggregate,
        patients,
    })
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
    let population = scenario.population()?;
    let own_station;
    let station = match &population {
        Some(p) => &p.members[0].station,
        None => {
            own_station = scenario.station()?;
            &own_station
        }
    };
    let mut problem = scenario.problem(station);
    problem.population = population.as_ref();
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
    let planes: Vec<PlaneOut> = results
        .iter()
        .map(|p| plane_out(p, station))
        .collect::<CliResult<_>>()?;
    let population_report = match &population {
        Some(p) => Some(pool.install(|| population_out(p, &problem, &results))?),
        None => None,
    };
    let summary = Summary {
        scenario: &scenario,
        planes,
        population: population_report,
        elapsed_s: elapsed,
    };
    if let Some(dir) = &args.out {
        write_outputs(dir, &summary, &results, &problem)?;
    }
    if args.json {
        return crate::output::print_json(&summary);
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

fn plane_out(p: &PlaneResult, station: &Station) -> CliResult<PlaneOut> {
    let mut grid = BTreeMap::new();
    let mut refined = BTreeMap::new();
    for o in &p.objectives {
        grid.insert(o.name.clone(), OptimumOut::new(&o.grid, station)?);
        if let Some(r) = &o.refined {
            refined.insert(o.name.clone(), OptimumOut::new(r, station)?);
        }
    }
    Ok(PlaneOut {
        name: p.map.plane.name.clone(),
        z: p.map.plane.z,
        grid,
        refined,
    })
}

fn print_summary(scenario: &Scenario, s: &Summary<'_>, threads: usize) {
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
    summary: &Summary<'_>,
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
fn print_torques(scenario: &Scenario, s: &Summary<'_>) {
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
