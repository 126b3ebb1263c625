//! The one MCAP writer of the project: schemas and channels added by value, messages written
//! with their log time, on the caller's thread or on a thread of its own (the same bytes
//! either way), and whole scenes of [`Message`]s at once ([`write_messages`]).
//!
//! The writer never reads the clock: the same messages give the same bytes. zstd runs
//! single-threaded for the same reason.

mod thread;

use crate::error::{Error, Result};
use crate::message::Message;
use crate::schema::Schema;
use ::mcap::records::MessageHeader;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use thread::Output;

/// How the file's chunks are compressed (either opens in Foxglove and every MCAP reader);
/// named `zstd` and `none` in files and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum Compression {
    /// zstd at [`WriteOptions::zstd_level`] (the default: the smaller files).
    #[default]
    Zstd,
    /// Uncompressed chunks: the fastest to write.
    None,
}

/// The largest zstd level the writer accepts.
pub const MAX_ZSTD_LEVEL: u32 = 19;

/// Options of a [`McapWriter`] (plain data; [`McapWriter::new`] validates them).
///
/// # Examples
/// ```
/// use viewer::{Compression, WriteOptions};
/// let options = WriteOptions::new().with_compression(Compression::None).with_library("my tool 1.0");
/// assert!(options.validate().is_ok());
/// assert!(WriteOptions::new().with_zstd_level(0).validate().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteOptions {
    /// How chunks are compressed.
    pub compression: Compression,
    /// zstd's level, 1–[`MAX_ZSTD_LEVEL`] (default 1).
    pub zstd_level: u32,
    /// The writing library's name and version, recorded in the file's header.
    pub library: String,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            compression: Compression::Zstd,
            zstd_level: 1,
            library: concat!("rehab-layout ", env!("CARGO_PKG_VERSION")).to_string(),
        }
    }
}

impl WriteOptions {
    /// The defaults: zstd level 1, this crate as the library.
    pub fn new() -> Self {
        Self::default()
    }

    /// With another compression.
    pub fn with_compression(mut self, compression: Compression) -> Self {
        self.compression = compression;
        self
    }

    /// With another zstd level.
    pub fn with_zstd_level(mut self, level: u32) -> Self {
        self.zstd_level = level;
        self
    }

    /// With another library name.
    pub fn with_library(mut self, library: impl Into<String>) -> Self {
        self.library = library.into();
        self
    }

    /// Checks the options: a zstd level in 1–[`MAX_ZSTD_LEVEL`].
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_ZSTD_LEVEL).contains(&self.zstd_level) {
            return Err(Error::InvalidOption {
                option: "zstd_level",
                reason: format!("{} is outside 1–{MAX_ZSTD_LEVEL}", self.zstd_level),
            });
        }
        Ok(())
    }

    fn create<W: Write + Seek>(&self, w: W) -> Result<::mcap::Writer<W>> {
        self.validate()?;
        Ok(::mcap::WriteOptions::new()
            .compression(match self.compression {
                Compression::Zstd => Some(::mcap::Compression::Zstd),
                Compression::None => None,
            })
            .compression_level(self.zstd_level)
            // Single-threaded zstd: the same bytes on any machine, and no per-write hand-off.
            .compression_threads(0)
            .profile("")
            .library(&self.library)
            .create(w)?)
    }
}

/// A channel added to a [`McapWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(u16);

/// An MCAP file being written to any `Write + Seek`.
///
/// # Examples
/// ```
/// use viewer::{schema, McapWriter, WriteOptions};
/// let mut w = McapWriter::new(std::io::Cursor::new(Vec::new()), &WriteOptions::new()).unwrap();
/// let note = viewer::Schema::json("rehab.Note", r#"{"type":"object"}"#);
/// let channel = w.add_channel("/note", &note).unwrap();
/// w.write(channel, 5, br#"{"text":"hello"}"#).unwrap();
/// let bytes = w.finish().unwrap().into_inner();
/// assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
/// ```
pub struct McapWriter<W: Write + Seek> {
    out: Output<W>,
    schema_ids: BTreeMap<&'static str, u16>,
    sequence: u32,
    buf: Vec<u8>,
}

impl<W: Write + Seek> McapWriter<W> {
    /// Starts a file on `w`.
    ///
    /// # Errors
    /// Invalid options, or the MCAP layer's error writing the header.
    pub fn new(w: W, options: &WriteOptions) -> Result<Self> {
        Ok(Self::start(Output::Direct(Box::new(options.create(w)?))))
    }

    /// Starts a file on `w` whose compression and writing run on a thread of their own while
    /// the caller prepares the next messages; the same bytes as [`McapWriter::new`]. Errors of
    /// the writer thread come back at the next call or at [`McapWriter::finish`].
    pub fn on_writer_thread(w: W, options: &WriteOptions) -> Result<Self>
    where
        W: Send + 'static,
    {
        Ok(Self::start(Output::on_thread(options.create(w)?)?))
    }

    fn start(out: Output<W>) -> Self {
        Self {
            out,
            schema_ids: BTreeMap::new(),
            sequence: 0,
            buf: Vec::with_capacity(4096),
        }
    }

    /// Adds a channel on `topic` whose messages follow `schema` (a schema added once serves
    /// every channel that names it).
    pub fn add_channel(&mut self, topic: &str, schema: &Schema) -> Result<ChannelId> {
        let sid = match self.schema_ids.get(schema.name) {
            Some(id) => *id,
            None => {
                let id = self.out.add_schema(
                    schema.name,
                    schema.encoding.as_str(),
                    schema.text.as_bytes(),
                )?;
                self.schema_ids.insert(schema.name, id);
                id
            }
        };
        let channel = self
            .out
            .add_channel(sid, topic, schema.encoding.message_encoding())?;
        Ok(ChannelId(channel))
    }

    /// Writes one message's bytes on `channel`, logged and published at `log_time_ns` (ns
    /// since the Unix epoch); messages are numbered in the order they are written.
    pub fn write(&mut self, channel: ChannelId, log_time_ns: u64, data: &[u8]) -> Result<()> {
        self.sequence += 1;
        let header = MessageHeader {
            channel_id: channel.0,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.out.write(&header, data)
    }

    /// Writes `message` as JSON on `channel` (a JSON channel), after checking that it holds
    /// no NaN or infinity ([`crate::finite::check`]); `topic` names it in errors.
    pub fn write_json<T: Serialize + ?Sized>(
        &mut self,
        channel: ChannelId,
        topic: &str,
        log_time_ns: u64,
        message: &T,
    ) -> Result<()> {
        crate::finite::check(message).map_err(|path| Error::NonFinite {
            topic: topic.to_string(),
            path,
        })?;
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let written =
            serde_json::to_writer(Appender(&mut buf), message).map_err(|e| Error::Serialise {
                topic: topic.to_string(),
                reason: e.to_string(),
            });
        let r = written.and_then(|()| self.write(channel, log_time_ns, &buf));
        self.buf = buf;
        r
    }

    /// Finishes the file (summary, indexes) and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        self.out.finish()
    }
}

/// A byte buffer as serde_json's writer, its writes inlined into the serialiser (through
/// `Vec`'s own `io::Write` they were calls, a tenth of a session scene's time).
struct Appender<'a>(&'a mut Vec<u8>);

impl std::io::Write for Appender<'_> {
    #[inline]
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0.extend_from_slice(bytes);
        Ok(bytes.len())
    }

    #[inline]
    fn write_all(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.0.extend_from_slice(bytes);
        Ok(())
    }

    #[inline]
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Writes `messages` into a new MCAP file on `w`, one channel per topic (in the order the
/// topics first appear), each message numbered in order; returns the inner writer.
///
/// # Errors
/// A message with a non-finite number ([`Error::NonFinite`], nothing is written past it), or
/// the MCAP layer's error.
pub fn write_messages<W: Write + Seek>(
    messages: &[Message],
    w: W,
    options: &WriteOptions,
) -> Result<W> {
    let mut out = McapWriter::new(w, options)?;
    let mut channels: BTreeMap<&str, ChannelId> = BTreeMap::new();
    for m in messages {
        if !channels.contains_key(m.topic.as_str()) {
            let id = out.add_channel(&m.topic, m.schema())?;
            channels.insert(&m.topic, id);
        }
    }
    for m in messages {
        out.write_json(channels[m.topic.as_str()], &m.topic, m.log_time_ns, &m.body)?;
    }
    out.finish()
}
