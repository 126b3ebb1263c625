//! Where a [`super::McapWriter`] sends its records: straight to the MCAP writer, or to the
//! writer on a thread of its own, so that the caller (a session being simulated) formats the
//! next messages while the previous ones are compressed and written.
//!
//! Both give the same bytes: there is one writer either way, and it receives the same calls
//! in the same order (the thread only changes when they run). Messages cross to the thread in
//! batches of about [`BATCH_BYTES`]; schemas and channels, which return an id, wait for it.

use crate::{Error, Result};
use ::mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

/// Message bytes gathered before a batch goes to the writer thread.
pub(super) const BATCH_BYTES: usize = 512 * 1024;

/// Batches in flight to the writer thread at most (the simulation waits beyond that).
const BATCHES_IN_FLIGHT: usize = 4;

/// The MCAP writer, here or on its own thread.
pub(super) enum Output<W: Write + Seek> {
    /// Every call runs on the caller's thread (boxed: the writer is over a kilobyte).
    Direct(Box<::mcap::Writer<W>>),
    /// The writer runs on a thread of its own.
    Thread(WriterThread<W>),
}

/// Messages gathered for the writer thread: each header with the end of its bytes in
/// `bytes`.
#[derive(Default)]
struct Batch {
    messages: Vec<(MessageHeader, usize)>,
    bytes: Vec<u8>,
}

/// What the writer thread is asked to do, in order.
enum Command {
    Messages(Batch),
    Schema {
        name: String,
        encoding: String,
        data: Vec<u8>,
        reply: Sender<::mcap::McapResult<u16>>,
    },
    Channel {
        schema_id: u16,
        topic: String,
        message_encoding: &'static str,
        reply: Sender<::mcap::McapResult<u16>>,
    },
    Finish,
}

/// The caller's side of a writer thread.
pub(super) struct WriterThread<W> {
    batch: Batch,
    to_writer: SyncSender<Command>,
    /// Written batches coming back to be filled again (no allocation per batch).
    recycled: Receiver<Batch>,
    /// The thread; taken when it is joined.
    handle: Option<JoinHandle<::mcap::McapResult<W>>>,
}

impl<W: Write + Seek> Output<W> {
    /// The writer moved to a thread of its own.
    pub(super) fn on_thread(writer: ::mcap::Writer<W>) -> Result<Self>
    where
        W: Send + 'static,
    {
        let (to_writer, commands) = mpsc::sync_channel(BATCHES_IN_FLIGHT);
        let (give_back, recycled) = mpsc::channel();
        let handle = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || run(writer, commands, &give_back))
            .map_err(|e| Error::Mcap(::mcap::McapError::Io(e)))?;
        Ok(Output::Thread(WriterThread {
            batch: Batch::default(),
            to_writer,
            recycled,
            handle: Some(handle),
        }))
    }

    /// `mcap::Writer::add_schema`.
    pub(super) fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> Result<u16> {
        match self {
            Output::Direct(w) => Ok(w.add_schema(name, encoding, data)?),
            Output::Thread(t) => t.ask(|reply| Command::Schema {
                name: name.to_string(),
                encoding: encoding.to_string(),
                data: data.to_vec(),
                reply,
            }),
        }
    }

    /// `mcap::Writer::add_channel` for a channel without metadata whose messages are in
    /// `message_encoding` (`json` or `cdr`).
    pub(super) fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &'static str,
    ) -> Result<u16> {
        match self {
            Output::Direct(w) => Ok(channel(w, schema_id, topic, message_encoding)?),
            Output::Thread(t) => t.ask(|reply| Command::Channel {
                schema_id,
                topic: topic.to_string(),
                message_encoding,
                reply,
            }),
        }
    }

    /// `mcap::Writer::write_to_known_channel`.
    pub(super) fn write(&mut self, header: &MessageHeader, data: &[u8]) -> Result<()> {
        match self {
            Output::Direct(w) => Ok(w.write_to_known_channel(header, data)?),
            Output::Thread(t) => {
                t.batch.bytes.extend_from_slice(data);
                t.batch.messages.push((*header, t.batch.bytes.len()));
                if t.batch.bytes.len() >= BATCH_BYTES {
                    t.send_batch()?;
                }
                Ok(())
            }
        }
    }

    /// Finishes the file (summary, indexes) and returns the inner writer.
    pub(super) fn finish(self) -> Result<W> {
        match self {
            Output::Direct(mut w) => {
                w.finish()?;
                Ok(w.into_inner())
            }
            Output::Thread(mut t) => {
                t.send_batch()?;
                t.send(Command::Finish)?;
                t.join()
            }
        }
    }
}

impl<W> WriterThread<W> {
    /// Sends the gathered messages (nothing when there are none).
    fn send_batch(&mut self) -> Result<()> {
        if self.batch.messages.is_empty() {
            return Ok(());
        }
        let next = self.recycled.try_recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.batch, next);
        self.send(Command::Messages(full))
    }

    /// Sends `command`; when the thread has stopped, its error.
    fn send(&mut self, command: Command) -> Result<()> {
        if self.to_writer.send(command).is_ok() {
            return Ok(());
        }
        Err(self.failure())
    }

    /// Sends what is gathered, then the command that `make` builds around a reply channel,
    /// and waits for the id it answers.
    fn ask(
        &mut self,
        make: impl FnOnce(Sender<::mcap::McapResult<u16>>) -> Command,
    ) -> Result<u16> {
        self.send_batch()?;
        let (reply, answer) = mpsc::channel();
        self.send(make(reply))?;
        match answer.recv() {
            Ok(id) => Ok(id?),
            Err(_) => Err(self.failure()),
        }
    }

    /// Why the thread stopped before it was asked to finish.
    fn failure(&mut self) -> Error {
        self.join()
            .err()
            .unwrap_or_else(|| stopped("the log writer stopped before it was finished"))
    }

    /// Waits for the thread's end: its writer, or the error that stopped it.
    fn join(&mut self) -> Result<W> {
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(result)) => Ok(result?),
            Some(Err(_)) => Err(stopped("the log writer's thread panicked")),
            None => Err(stopped("the log writer stopped after an earlier error")),
        }
    }
}

fn stopped(what: &str) -> Error {
    Error::Mcap(writer_error(what))
}

/// An I/O-kind MCAP error saying `what`.
fn writer_error(what: &str) -> ::mcap::McapError {
    ::mcap::McapError::Io(std::io::Error::other(what))
}

/// A channel without metadata on `writer`.
fn channel<W: Write + Seek>(
    writer: &mut ::mcap::Writer<W>,
    schema_id: u16,
    topic: &str,
    message_encoding: &str,
) -> ::mcap::McapResult<u16> {
    writer.add_channel(schema_id, topic, message_encoding, &BTreeMap::new())
}

/// Sends the id (or its error) back to the caller; a failure also stops the thread, saying
/// what could not be added.
fn answer(
    id: ::mcap::McapResult<u16>,
    reply: &Sender<::mcap::McapResult<u16>>,
    what: &str,
) -> ::mcap::McapResult<()> {
    let failed = id.is_err();
    let _ = reply.send(id);
    if failed {
        return Err(writer_error(what));
    }
    Ok(())
}

/// The writer thread: carries out the commands in order until `Finish`, or until one fails
/// (its error is the thread's result; the caller sees it at its next call).
fn run<W: Write + Seek>(
    mut writer: ::mcap::Writer<W>,
    commands: Receiver<Command>,
    give_back: &Sender<Batch>,
) -> ::mcap::McapResult<W> {
    for command in commands {
        match command {
            Command::Messages(mut batch) => {
                let mut start = 0;
                for (header, end) in &batch.messages {
                    writer.write_to_known_channel(header, &batch.bytes[start..*end])?;
                    start = *end;
                }
                batch.messages.clear();
                batch.bytes.clear();
                let _ = give_back.send(batch);
            }
            Command::Schema {
                name,
                encoding,
                data,
                reply,
            } => answer(
                writer.add_schema(&name, &encoding, &data),
                &reply,
                "a schema could not be added",
            )?,
            Command::Channel {
                schema_id,
                topic,
                message_encoding,
                reply,
            } => answer(
                channel(&mut writer, schema_id, &topic, message_encoding),
                &reply,
                "a channel could not be added",
            )?,
            Command::Finish => {
                writer.finish()?;
                return Ok(writer.into_inner());
            }
        }
    }
    // The sink was dropped unfinished: nothing to return.
    Err(writer_error("the log was dropped before it was finished"))
}
