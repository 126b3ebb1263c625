//! The one harness of the CLI tests: the binary, its runs and what they must print, temporary
//! folders, and the one reader of the MCAP files the binary writes (JSON and CDR messages alike,
//! each with its channel's schema) with a transform buffer that composes `/tf` as a viewer does.

use std::path::Path;
use std::process::{Command, Output};

/// The `rehab-layout` binary under test.
pub(crate) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rehab-layout"))
}

/// Runs the binary with `args` in the current folder.
pub(crate) fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

/// Runs the binary with `args` in `dir`.
pub(crate) fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("binary runs")
}

/// Asserts that a run succeeded and returns its standard output.
pub(crate) fn succeeded(args: &[&str], out: Output) -> String {
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Runs `args`, asserts success, returns standard output.
pub(crate) fn ok(args: &[&str]) -> String {
    succeeded(args, run(args))
}

/// Runs `args` in `dir`, asserts success, returns standard output.
pub(crate) fn ok_in(dir: &Path, args: &[&str]) -> String {
    succeeded(args, run_in(dir, args))
}

/// Runs `args` (which should include `--json`), asserts success, parses standard output.
pub(crate) fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(args)).expect("valid JSON")
}

/// Asserts that a run exited with `code`, naming `needle` on one line of stderr (clap's usage
/// errors keep their standard form), without a panic; returns stderr.
pub(crate) fn failed(args: &[&str], out: &Output, code: i32, needle: &str) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let usage = err.contains("Usage:") || err.contains("For more information, try '--help'");
    assert!(
        usage || err.trim_end().lines().count() == 1,
        "one line: {err}"
    );
    err
}

/// `args` is bad input: exit code 2, one line naming `needle`.
pub(crate) fn fails_with(args: &[&str], needle: &str) {
    failed(args, &run(args), 2, needle);
}

/// `args` in `dir` exits with `code`, one line naming `needle`; returns stderr.
pub(crate) fn fails_in(dir: &Path, args: &[&str], code: i32, needle: &str) -> String {
    failed(args, &run_in(dir, args), code, needle)
}

/// A fresh temporary folder, removed when dropped.
pub(crate) fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

/// The MCAP files the binary writes, read as a viewer reads them.
pub(crate) mod mcap {
    use kinematics::nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
    use std::collections::BTreeMap;
    use std::path::Path;

    /// One message with its channel's schema; the body as JSON (a CDR body decoded field by
    /// field from its `ros2msg` schema).
    pub(crate) struct Msg {
        pub(crate) topic: String,
        pub(crate) log_time: u64,
        pub(crate) schema_name: String,
        pub(crate) schema_encoding: String,
        pub(crate) schema: String,
        pub(crate) body: serde_json::Value,
    }

    /// Every message of the MCAP file at `path`, in file order.
    pub(crate) fn messages(path: &Path) -> Vec<Msg> {
        messages_of(&std::fs::read(path).expect("the log exists"))
    }

    /// Every message of an MCAP file's bytes, in file order.
    pub(crate) fn messages_of(bytes: &[u8]) -> Vec<Msg> {
        ::mcap::MessageStream::new(bytes)
            .expect("an MCAP file")
            .map(|m| {
                let m = m.expect("a message");
                let schema = m.channel.schema.as_ref().expect("a schema");
                let text = String::from_utf8(schema.data.to_vec()).expect("UTF-8 schema");
                let body = match (
                    m.channel.message_encoding.as_str(),
                    schema.encoding.as_str(),
                ) {
                    ("json", "jsonschema") => serde_json::from_slice(&m.data).expect("JSON"),
                    ("cdr", "ros2msg") => ros2msg::decode(&text, &m.data),
                    other => panic!("{}: encodings {other:?}", m.channel.topic),
                };
                Msg {
                    topic: m.channel.topic.clone(),
                    log_time: m.log_time,
                    schema_name: schema.name.clone(),
                    schema_encoding: schema.encoding.clone(),
                    schema: text,
                    body,
                }
            })
            .collect()
    }

    /// A reader of CDR messages driven by their `ros2msg` schema, written from the two formats'
    /// definitions (as Foxglove reads them, without the writer's types): the schema's fields
    /// in order, each primitive aligned to its size from the start of the body, strings with
    /// their length and NUL, nested types from the schema's `MSG:` sections.
    pub(crate) mod ros2msg {
        use serde_json::{Map, Value};
        use std::collections::BTreeMap;

        type Definitions = BTreeMap<String, Vec<(String, String)>>;

        /// The message as JSON, field names as in the schema; panics on any mismatch.
        pub(crate) fn decode(schema: &str, data: &[u8]) -> Value {
            let defs = definitions(schema);
            assert_eq!(&data[..4], &[0, 1, 0, 0], "little-endian plain CDR");
            let mut r = Reader {
                body: &data[4..],
                at: 0,
            };
            let value = r.message(&defs, "");
            assert!(r.body.len() - r.at < 4, "bytes left after the message");
            value
        }

        /// Each type's fields `(type, name)`, the schema's own type under "".
        fn definitions(schema: &str) -> Definitions {
            let mut defs = Definitions::new();
            let (mut name, mut fields) = (String::new(), Vec::new());
            for line in schema.lines() {
                let line = line.split('#').next().unwrap().trim();
                if line.is_empty() {
                    continue;
                }
                if line.chars().all(|c| c == '=') {
                    defs.insert(std::mem::take(&mut name), std::mem::take(&mut fields));
                } else if let Some(n) = line.strip_prefix("MSG: ") {
                    name = n.to_string();
                } else {
                    let mut words = line.split_whitespace();
                    let (ty, field) = (words.next().unwrap(), words.next().unwrap());
                    fields.push((ty.to_string(), field.to_string()));
                }
            }
            defs.insert(name, fields);
            defs
        }

        struct Reader<'a> {
            body: &'a [u8],
            at: usize,
        }

        impl Reader<'_> {
            fn take<const N: usize>(&mut self) -> [u8; N] {
                let align = N.min(8);
                self.at = self.at.div_ceil(align) * align;
                let bytes = self.body[self.at..self.at + N].try_into().unwrap();
                self.at += N;
                bytes
            }

            fn message(&mut self, defs: &Definitions, ty: &str) -> Value {
                let fields = defs
                    .get(ty)
                    .unwrap_or_else(|| panic!("no definition of {ty}"));
                let mut m = Map::new();
                for (ty, name) in fields {
                    let v = match ty.as_str() {
                        "float64" => f64::from_le_bytes(self.take()).into(),
                        "int32" => i32::from_le_bytes(self.take()).into(),
                        "uint32" => u32::from_le_bytes(self.take()).into(),
                        "bool" => match self.take::<1>()[0] {
                            0 => false,
                            1 => true,
                            b => panic!("bool {b}"),
                        }
                        .into(),
                        "string" => {
                            let n = u32::from_le_bytes(self.take()) as usize;
                            let bytes = &self.body[self.at..self.at + n];
                            self.at += n;
                            assert_eq!(bytes.last(), Some(&0), "a string ends in NUL");
                            String::from_utf8(bytes[..n - 1].to_vec()).unwrap().into()
                        }
                        nested => self.message(defs, nested),
                    };
                    m.insert(name.clone(), v);
                }
                Value::Object(m)
            }
        }
    }

    /// A rigid transform.
    pub(crate) type Iso = Isometry3<f64>;

    /// `{"x", "y", "z"}` as a vector.
    pub(crate) fn vec3(v: &serde_json::Value) -> Vector3<f64> {
        let f = |k: &str| v[k].as_f64().unwrap();
        Vector3::new(f("x"), f("y"), f("z"))
    }

    /// `{"x", "y", "z", "w"}` as a unit quaternion.
    pub(crate) fn quat(r: &serde_json::Value) -> UnitQuaternion<f64> {
        let f = |k: &str| r[k].as_f64().unwrap();
        UnitQuaternion::from_quaternion(Quaternion::new(f("w"), f("x"), f("y"), f("z")))
    }

    /// A `foxglove.FrameTransform`'s transform.
    pub(crate) fn iso(t: &serde_json::Value) -> Iso {
        Iso::from_parts(
            Translation3::from(vec3(&t["translation"])),
            quat(&t["rotation"]),
        )
    }

    /// A transform buffer that keeps the latest transform of every child frame, as Foxglove
    /// does.
    #[derive(Default)]
    pub(crate) struct Tree(BTreeMap<String, (String, Iso)>);

    impl Tree {
        /// Takes in a `foxglove.FrameTransforms` message.
        pub(crate) fn add(&mut self, tf: &serde_json::Value) {
            for t in tf["transforms"].as_array().unwrap() {
                let child = t["child_frame_id"].as_str().unwrap().to_string();
                let parent = t["parent_frame_id"].as_str().unwrap().to_string();
                self.0.insert(child, (parent, iso(t)));
            }
        }

        /// The pose of `frame` in `world`, `None` when the tree does not connect them.
        pub(crate) fn try_world(&self, frame: &str) -> Option<Iso> {
            let mut pose = Iso::identity();
            let mut at = frame.to_string();
            let mut hops = 0;
            while at != "world" {
                let (parent, t) = self.0.get(&at)?;
                pose = t * pose;
                at = parent.clone();
                hops += 1;
                assert!(hops < 1000, "{frame}: a cycle in the frame tree");
            }
            Some(pose)
        }

        /// The pose of `frame` in `world`; panics when the tree does not connect them.
        pub(crate) fn world(&self, frame: &str) -> Iso {
            self.try_world(frame)
                .unwrap_or_else(|| panic!("{frame} is not connected to world"))
        }
    }
}
