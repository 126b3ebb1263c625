//! Choosing the chain a command works on: a preset, a URDF file, or the patient's arm.

use crate::error::{CliError, CliResult};
use crate::values;
use clap::Args;
use kinematics::human::{HumanArm, SegmentLengths, Side};
use kinematics::{preset, urdf, Chain, JointKind, Pose, Translation3};
use std::path::PathBuf;

/// Where a robot chain comes from: a preset, or a URDF file between two links (shared by
/// every command that takes a robot).
#[derive(Debug, Args)]
pub(crate) struct ChainArgs {
    /// Preset name (see `rehab-layout robots`; fk and ik also take `human`, the patient's
    /// arm). Default: ur5e-thesis for fk and ik, panda for map and place.
    #[arg(long)]
    pub(crate) robot: Option<String>,
    /// Load the chain from a URDF file instead of a preset (needs --base-link and --tip-link).
    #[arg(long, value_name = "FILE", conflicts_with = "robot")]
    pub(crate) urdf: Option<PathBuf>,
    /// Root link of the chain in the URDF file.
    #[arg(long, requires = "urdf")]
    pub(crate) base_link: Option<String>,
    /// Tip link of the chain in the URDF file.
    #[arg(long, requires = "urdf")]
    pub(crate) tip_link: Option<String>,
    /// Tool offset from the flange X,Y,Z (m) and optionally ROLL,PITCH,YAW (degrees, fixed x,
    /// y, z axes as in URDF), in the flange frame: replaces the preset's own `tool` (for
    /// example the handle the patient holds).
    #[arg(long, value_name = "X,Y,Z[,R,P,Y]", allow_hyphen_values = true)]
    pub(crate) tool: Option<String>,
}

impl ChainArgs {
    /// The preset name asked for, or `default`.
    pub(crate) fn preset_name<'a>(&'a self, default: &'a str) -> &'a str {
        self.robot.as_deref().unwrap_or(default)
    }

    /// The URDF chain when `--urdf` is given.
    pub(crate) fn urdf_chain(&self) -> CliResult<Option<(Chain, String)>> {
        let Some(path) = &self.urdf else {
            return Ok(None);
        };
        let (Some(root), Some(tip)) = (&self.base_link, &self.tip_link) else {
            return Err(CliError::input("--urdf needs --base-link and --tip-link"));
        };
        let chain = urdf::load_file(path, root, tip)?;
        Ok(Some((chain, format!("{} ({tip})", path.display()))))
    }

    /// The chain: the URDF file's, or the preset (`default` when --robot is omitted), with
    /// `--tool` applied.
    pub(crate) fn chain(&self, default: &str) -> CliResult<Chain> {
        let chain = match self.urdf_chain()? {
            Some((chain, _)) => chain,
            None => load_preset(self.preset_name(default))?,
        };
        self.with_tool(chain)
    }

    /// `chain` with the `--tool` offset, when given.
    pub(crate) fn with_tool(&self, mut chain: Chain) -> CliResult<Chain> {
        let Some(text) = &self.tool else {
            return Ok(chain);
        };
        let v = values::numbers("--tool", text)?;
        let (xyz, rpy) = match v.len() {
            3 => ([v[0], v[1], v[2]], [0.0; 3]),
            6 => ([v[0], v[1], v[2]], [v[3], v[4], v[5]]),
            n => {
                return Err(CliError::input(format!(
                    "--tool: {n} values; give X,Y,Z or X,Y,Z,ROLL,PITCH,YAW"
                )))
            }
        };
        let [r, p, y] = rpy.map(f64::to_radians);
        let rotation = kinematics::rotation_from_rpy(r, p, y);
        chain.set_tool(Pose::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            rotation,
        ));
        Ok(chain)
    }
}

/// Options that select a robot or the patient's arm (fk, ik).
#[derive(Debug, Args)]
pub(crate) struct RobotArgs {
    #[command(flatten)]
    pub(crate) source: ChainArgs,
    #[command(flatten)]
    pub(crate) patient: PatientArgs,
    /// Base position X,Y,Z in metres (world frame); the preset's mounting rotation is kept.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub(crate) base: Option<String>,
}

/// The preset fk and ik use without --robot.
const FK_IK_DEFAULT_ROBOT: &str = "ur5e-thesis";

/// Options that describe the patient.
#[derive(Debug, Args)]
pub(crate) struct PatientArgs {
    /// Patient height in metres, 1.0–2.3 (segment lengths scale with it: arm 0.161 h, forearm 0.146 h, hand 0.106 h).
    #[arg(long, default_value_t = 1.70, allow_hyphen_values = true)]
    pub height: f64,
    /// Measured segment lengths in metres: arm,forearm,hand (overrides --height).
    #[arg(long, value_name = "A,F,H", allow_hyphen_values = true)]
    pub arm_lengths: Option<String>,
    /// Which arm.
    #[arg(long, value_parser = values::named::<Side>, default_value = "right")]
    pub side: Side,
}

impl PatientArgs {
    /// The patient's arm model.
    pub(crate) fn arm(&self) -> CliResult<HumanArm> {
        let lengths = match &self.arm_lengths {
            Some(text) => {
                let [a, f, h] = values::exactly::<3>("--arm-lengths", text)?;
                SegmentLengths::new(a, f, h)
                    .map_err(|e| CliError::input(format!("--arm-lengths: {e}")))?
            }
            None => SegmentLengths::from_height(self.height).map_err(|_| {
                CliError::input(format!(
                    "--height: {} m is outside {:.1}–{:.1} m",
                    self.height,
                    kinematics::human::HEIGHT_RANGE.0,
                    kinematics::human::HEIGHT_RANGE.1
                ))
            })?,
        };
        Ok(HumanArm {
            lengths,
            side: self.side,
        })
    }
}

/// Joint values as typed (degrees for revolute joints, metres for prismatic ones) in the
/// library's units (radians, metres).
pub(crate) fn joints_from_cli(chain: &Chain, values: &[f64]) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .zip(values)
        .map(|(j, v)| match j.kind {
            JointKind::Revolute => v.to_radians(),
            JointKind::Prismatic => *v,
        })
        .collect()
}

/// Joint values in the command line's units (see [`joints_from_cli`]).
pub(crate) fn joints_to_cli(chain: &Chain, q: &[f64]) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .zip(q)
        .map(|(j, v)| match j.kind {
            JointKind::Revolute => v.to_degrees(),
            JointKind::Prismatic => *v,
        })
        .collect()
}

/// A preset robot by name, with the CLI's error wording.
pub(crate) fn load_preset(name: &str) -> CliResult<Chain> {
    preset::load(name).map_err(|e| match e {
        kinematics::Error::UnknownPreset { name, known } => CliError::input(format!(
            "--robot: unknown robot '{name}'; known robots: {known}, human"
        )),
        other => other.into(),
    })
}

/// The chain chosen, with a label for output.
pub(crate) struct Selected {
    /// The chain, base applied.
    pub chain: Chain,
    /// What to call it in output.
    pub label: String,
    /// Whether it is the patient's arm (whose postures must respect its joint limits).
    pub human: bool,
}

impl RobotArgs {
    /// Builds the chain the options describe.
    pub(crate) fn select(&self) -> CliResult<Selected> {
        let name = self.source.preset_name(FK_IK_DEFAULT_ROBOT);
        let human = self.source.urdf.is_none() && name == "human";
        let (mut chain, label) = if let Some(found) = self.source.urdf_chain()? {
            found
        } else if human {
            let arm = self.patient.arm()?;
            (arm.chain()?, format!("human ({} arm)", arm.side.as_str()))
        } else {
            (load_preset(name)?, name.to_string())
        };
        if !human {
            chain = self.source.with_tool(chain)?;
        } else if self.source.tool.is_some() {
            return Err(CliError::input("--tool: the patient's arm takes no tool"));
        }
        if let Some(text) = &self.base {
            let [x, y, z] = values::exactly::<3>("--base", text)?;
            let rot = chain.base().rotation;
            chain.set_base(Pose::from_parts(Translation3::new(x, y, z), rot));
        }
        Ok(Selected {
            chain,
            label,
            human,
        })
    }
}
