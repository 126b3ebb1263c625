//! The robot, flange orientation, index, redundancy and obstacles that `map` and `place` share.

use crate::error::{as_flag, CliError, CliResult};
use crate::robot::ChainArgs;
use crate::values;
use clap::Args;
use kinematics::{pose_from_rows, Chain, Rotation3};
use optimiser::workspace::{MapGeometry, MapIndex, MapSpec, Redundancy};
use std::path::PathBuf;

/// Robot selection and the fixed orientation, shared by `map` and `place`.
#[derive(Debug, Args)]
pub(crate) struct ArmArgs {
    /// The robot (default preset: panda).
    #[command(flatten)]
    source: ChainArgs,
    /// Fixed end-effector rotation, row by row (default: CAD&A 2023's rows (0,0,1), (0,1,0), (-1,0,0)).
    #[arg(long, value_name = "R11,...,R33", allow_hyphen_values = true)]
    rotation: Option<String>,
    /// Index to map.
    /// (yoshikawa: sqrt(det(J Jᵀ)) of the full Jacobian; translational: of its 3 × n
    /// translational block; inverse-condition: σ_min/σ_max; force-capacity: the largest force
    /// along --direction before a joint's torque limit, N; torque-capacity: the same with the
    /// robot's own weight held, along --direction or, without it, the smallest over every
    /// direction, N — needs link inertials, docs/loads.md.)
    #[arg(long, default_value = "yoshikawa")]
    index: String,
    /// Direction of the force for --index force-capacity (default 0,0,-1: downwards) or
    /// torque-capacity (default: every direction); refused with any other index, which has
    /// no direction.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    direction: Option<String>,
    /// Redundancy resolution.
    /// (seed: the first solution of the point's fixed list of starts — the closed-form branch
    /// nearest the middle of the joint ranges for UR arms; maximise: the best over every start
    /// or branch, climbed over the self-motion for redundant arms.) In a map and in `place`.
    #[arg(long, value_parser = values::named::<Redundancy>, default_value = "seed")]
    pub(crate) redundancy: Redundancy,
    /// Obstacles in the robot's base frame (a TOML file of `[[obstacle]]` entries, the scenario
    /// format, and an optional clearance_m): no configuration closer to them than the margin
    /// is used.
    #[arg(long, value_name = "FILE.toml")]
    obstacles: Option<PathBuf>,
    /// Do not treat the robot's mounting surface (the half-space below its base plane) as an
    /// obstacle (it is by default, for robots with collision solids).
    #[arg(long)]
    no_mount: bool,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
}

impl ArmArgs {
    /// The robot (default: the Panda).
    pub(crate) fn chain(&self) -> CliResult<Chain> {
        self.source.chain("panda")
    }

    /// `--rotation`, or CAD&A 2023's.
    pub(crate) fn rotation(&self) -> CliResult<Rotation3> {
        let r = match &self.rotation {
            Some(t) => values::exactly::<9>("--rotation", t)?,
            None => [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0],
        };
        pose_from_rows(
            [0.0; 3],
            [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
        )
        .map(|p| p.rotation)
        .map_err(|e| CliError::input(format!("--{e}")))
    }

    /// `--index` (with `--direction` for force-capacity and torque-capacity).
    pub(crate) fn index(&self) -> CliResult<MapIndex> {
        if self.index == "torque-capacity" {
            let d = match &self.direction {
                Some(text) => Some(values::exactly::<3>("--direction", text)?),
                None => None,
            };
            return Ok(MapIndex::TorqueCapacity(d));
        }
        let d = match (&self.direction, self.index == "force-capacity") {
            (Some(text), true) => values::exactly::<3>("--direction", text)?,
            (None, true) => [0.0, 0.0, -1.0],
            (Some(_), false) => {
                return Err(CliError::input(format!(
                    "--direction: only with --index force-capacity or torque-capacity (--index {} has no direction)",
                    self.index
                )))
            }
            (None, false) => [0.0, 0.0, -1.0],
        };
        MapIndex::from_name(&self.index, d).map_err(as_flag)
    }

    /// The map of box `b` (XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX) at `step` with these options.
    pub(crate) fn map_spec(&self, b: [f64; 6], step: f64) -> CliResult<MapSpec> {
        Ok(MapSpec {
            x: (b[0], b[1]),
            y: (b[2], b[3]),
            z: (b[4], b[5]),
            step,
            rotation: self.rotation()?,
            index: self.index()?,
            redundancy: self.redundancy,
        })
    }

    /// What configurations must clear (the mounting surface unless --no-mount, and
    /// --obstacles), and what that covers.
    pub(crate) fn obstacles(
        &self,
        chain: &Chain,
    ) -> CliResult<(Option<optimiser::collision::Collisions>, MapGeometry)> {
        let (shapes, clearance, origin) = match &self.obstacles {
            Some(path) => {
                let file = crate::obstacles::read(path)?;
                (
                    file.obstacle,
                    file.clearance_m.unwrap_or(0.0),
                    path.display().to_string(),
                )
            }
            None => (Vec::new(), 0.0, String::new()),
        };
        optimiser::workspace::map_obstacles(chain, &shapes, clearance, !self.no_mount, &origin)
            .map_err(as_flag)
    }

    /// The heights the patient can work at: at or above the mounting surface when it is an
    /// obstacle, `min_z` when given.
    pub(crate) fn min_z(&self, geometry: &MapGeometry, min_z: Option<f64>) -> CliResult<f64> {
        match min_z {
            Some(z) if !z.is_finite() => Err(CliError::input("--min-z: not a finite number")),
            Some(z) => Ok(z),
            None if geometry.mount => Ok(0.0),
            None => Ok(f64::NEG_INFINITY),
        }
    }

    /// The worker pool of `--threads`.
    pub(crate) fn pool(&self) -> CliResult<rayon::ThreadPool> {
        crate::threads::pool(self.threads)
    }
}
