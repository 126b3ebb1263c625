//! Writing a session's MCAP log from the command line: atomically, on a writer thread, with
//! its 3-D scene when asked for; and the line that says where the scene's robot missed.

use crate::error::{CliError, CliResult};
use crate::files::write_atomic_with;
use exercise::log::{LogOptions, McapSink};
use exercise::scene::{SceneSink, SessionScene};
use exercise::session::SampleSink;
use std::io::Write;

/// Writes one MCAP log at `path` atomically, filled by `fill` through an MCAP sink on a writer
/// thread, with the 3-D channels of `scene` when given. Returns `fill`'s value and the scene
/// steps at which the robot could not reach the handle.
pub(crate) fn write_log<T>(
    path: &std::path::Path,
    options: LogOptions,
    scene: Option<SessionScene>,
    fill: impl FnOnce(&mut dyn SampleSink) -> exercise::Result<T>,
) -> CliResult<(T, u64)> {
    write_atomic_with(path, |file| {
        let run = || -> exercise::Result<(T, u64)> {
            // Compressed and written on a thread of its own while the session runs (the
            // same bytes); the handle is a second one on the same open file.
            let handle = file.try_clone().map_err(|e| exercise::Error::Io {
                path: path.display().to_string(),
                source: e,
            })?;
            let sink = McapSink::on_writer_thread(std::io::BufWriter::new(handle), options)?;
            let (value, unreached, out) = match scene {
                Some(scene) => {
                    let mut sink = SceneSink::new(sink, scene)?;
                    let value = fill(&mut sink)?;
                    let unreached = sink.unreached_steps();
                    (value, unreached, sink.finish()?)
                }
                None => {
                    let mut sink = sink;
                    let value = fill(&mut sink)?;
                    (value, 0, sink.finish()?)
                }
            };
            let mut out = out;
            out.flush().map_err(|e| exercise::Error::Io {
                path: path.display().to_string(),
                source: e,
            })?;
            Ok((value, unreached))
        };
        run().map_err(|e| CliError::from(e.at(path)))
    })
}

/// A line on the robot's reach in the scene, when it missed the handle.
/// `recorded`: the rows carried the robot's joints.
pub(crate) fn print_unreached(unreached: u64, recorded: bool) {
    if unreached == 0 {
        return;
    }
    if recorded {
        println!(
            "3-D scene: at {unreached} scene step(s) the recorded joints put the robot's tool more than {} m from the recorded TCP (/robot/joints says reached: false): give the --robot that made the recording",
            exercise::scene::RECORDED_TCP_TOLERANCE_M
        );
    } else {
        println!(
            "3-D scene: the robot could not reach the handle pose at {unreached} scene step(s) (joints held; /robot/joints says reached: false; place it with --base or pick another --robot)"
        );
    }
}
