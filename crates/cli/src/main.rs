//! `rehab-layout`: design cobot stations for upper-limb rehabilitation.
//!
//! Units at the command line: metres and degrees. Bad input prints one line on stderr and
//! exits with code 2 (see `error` for every exit code).

/// `println!` that never panics: see [`output::write_stdout`].
macro_rules! println {
    () => {
        $crate::output::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that never panics: see [`output::write_stderr`].
macro_rules! eprintln {
    ($($arg:tt)*) => {
        $crate::output::write_stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

mod clock;
mod commands;
mod drawing;
mod error;
mod files;
mod folder_lock;
mod obstacles;
mod output;
mod plot;
mod robot;
mod scenario;
mod threads;
mod values;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Design cobot stations for upper-limb rehabilitation.
///
/// Lengths are in metres and angles in degrees; the world frame is the patient frame
/// (origin at the shoulder centre, +y forward, +z up).
#[derive(Debug, Parser)]
#[command(
    name = "rehab-layout",
    version,
    about = "Design cobot stations for upper-limb rehabilitation.",
    after_help = "Units: metres and degrees at the command line and in data files (radians only inside the library crates). World frame = patient frame: origin at the shoulder centre, +y forward, +z up. Exit codes: 0 done; 1 no solution or a failure outside the input (a full disk); 2 bad input; 130 interrupted; 141 standard output closed."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List the robot presets with DOF, DH convention and source.
    Robots {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Forward kinematics of one configuration (degrees in, metres out).
    Fk(commands::fk::FkArgs),
    /// Inverse kinematics: numerical from a seed, or every closed-form branch (--all).
    Ik(commands::ik::IkArgs),
    /// Joint torques of one state (RNEA with gravity, payload and a tool wrench), gravity
    /// torques, mass matrix and the margins to the torque limits.
    Dynamics(commands::dynamics::DynamicsArgs),
    /// Layout quality I_av (human-robot ellipsoid alignment) of one robot base position.
    Index(commands::index::IndexArgs),
    /// Optimise the robot base position: grid over candidate planes, then Nelder-Mead.
    Optimise(commands::optimise::OptimiseArgs),
    /// Run a study: a base scenario swept over axes, one layout optimisation per case,
    /// streamed to a results folder (shards, --resume).
    Batch(commands::batch::BatchArgs),
    /// The station in 3-D: an MCAP file for Foxglove (frame tree, robot, patient, ellipsoids).
    Scene(commands::scene::SceneArgs),
    /// Check a fixed station against its quality bar (exit 0 pass, 1 fail, 2 bad input).
    Check(commands::check::CheckArgs),
    /// Join the results folders of a study's shards into one, checking every case is there once.
    Merge(commands::merge::MergeArgs),
    /// Manipulability map of a robot's workspace for a fixed end-effector orientation.
    Map(commands::map::MapArgs),
    /// Best placement of an exercise trajectory in a slice of the workspace (m_opt).
    Place(commands::place::PlaceArgs),
    /// Simulate an exercise session (or a cohort) and write MCAP logs.
    Simulate(Box<commands::simulate::SimulateArgs>),
    /// Clinical metrics of MCAP session logs, per repetition and per mode.
    Report(commands::report::ReportArgs),
    /// Convert a recorded RTDE CSV session into the same MCAP layout.
    ImportRtde(commands::import_rtde::ImportArgs),
}

fn main() -> ExitCode {
    files::install_signal_cleanup();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to standard output (a failure there is reported); usage
            // errors to standard error with clap's usual text and exit code 2.
            if e.use_stderr() {
                eprintln!("{}", e.render().to_string().trim_end());
                return ExitCode::from(error::EXIT_INPUT);
            }
            println!("{}", e.render().to_string().trim_end());
            output::flush_stdout();
            return ExitCode::SUCCESS;
        }
    };
    let result = match &cli.command {
        Command::Robots { json } => commands::robots::run(*json),
        Command::Fk(args) => commands::fk::run(args),
        Command::Ik(args) => commands::ik::run(args),
        Command::Dynamics(args) => commands::dynamics::run(args),
        Command::Index(args) => commands::index::run(args),
        Command::Optimise(args) => commands::optimise::run(args),
        Command::Batch(args) => commands::batch::run(args),
        Command::Merge(args) => commands::merge::run(args),
        Command::Check(args) => commands::check::run(args),
        Command::Scene(args) => commands::scene::run(args),
        Command::Map(args) => commands::map::run(args),
        Command::Place(args) => commands::place::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Report(args) => commands::report::run(args),
        Command::ImportRtde(args) => commands::import_rtde::run(args),
    };
    match result {
        Ok(()) => {
            output::flush_stdout();
            ExitCode::SUCCESS
        }
        Err(e) => {
            files::abandon_all();
            output::flush_stdout();
            eprintln!("error: {e}");
            ExitCode::from(e.code)
        }
    }
}
