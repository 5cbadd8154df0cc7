//! The recording's sinks (file, new viewer, running viewer, stdout), and how each log call
//! reaches them: see [`Recording::log`].

use super::{APP_ID, TIMELINE, blueprint};
use rerun::log::{Chunk, ChunkError, RowId};
use rerun::sink::{FileSink, FileSinkError, GrpcSink, LogSink, SinkFlushError};
use rerun::{AsComponents, EntityPath, RecordingStream, RecordingStreamError, TimeCell, TimePoint};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// What can go wrong opening or writing the recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("--stdout would write binary data to a terminal: pipe it, e.g. `rotacc --stdout | rerun -`")]
    StdoutIsATerminal,
    #[error("cannot create {}", path.display())]
    CreateFile { path: PathBuf, source: FileSinkError },
    #[error("cannot stream to stdout")]
    Stdout(#[source] FileSinkError),
    #[error("cannot start a Rerun viewer (is `rerun` on PATH?)")]
    Spawn(#[source] rerun::SpawnError),
    #[error("invalid viewer URL {url:?}")]
    ViewerUrl { url: String, source: rerun::external::re_uri::Error },
    #[error("cannot open the recording")]
    Open(#[source] RecordingStreamError),
    #[error("cannot log {path}")]
    Log { path: EntityPath, source: ChunkError },
    #[error("cannot write the recording")]
    Write(#[source] SinkFlushError),
}

/// Where the recording goes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sinks<'a> {
    /// A file, written under this very name.
    pub file: Option<&'a Path>,
    /// A new viewer, started from PATH.
    pub spawn: bool,
    /// A running viewer at this URL.
    pub connect: Option<&'a str>,
    /// Stdout, which must not be a terminal.
    pub stdout: bool,
}

/// When a logged value holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// Always.
    Static,
    /// At this time of the timeline `sigma_deg`.
    Slice(i64),
}

/// An open recording.
pub struct Recording {
    stream: RecordingStream,
}

impl Recording {
    /// Opens the recording `id` on `sinks`, laid out for `contents`; `None` when there is no sink.
    pub fn open(sinks: &Sinks, id: &str, contents: &blueprint::Contents) -> Result<Option<Self>, RecordError> {
        if sinks.stdout && std::io::stdout().is_terminal() {
            return Err(RecordError::StdoutIsATerminal);
        }
        let mut out: Vec<Box<dyn LogSink>> = Vec::new();
        if let Some(path) = sinks.file {
            let file = FileSink::new(path).map_err(|source| RecordError::CreateFile { path: path.into(), source })?;
            out.push(Box::new(file));
        }
        if sinks.spawn {
            let viewer = rerun::spawn(&rerun::SpawnOptions::default()).map_err(RecordError::Spawn)?;
            let url = format!("rerun+http://127.0.0.1:{}/proxy", viewer.port);
            out.push(Box::new(GrpcSink::new(parse_url(&url)?)));
        }
        if let Some(url) = sinks.connect {
            out.push(Box::new(GrpcSink::new(parse_url(url)?)));
        }
        if sinks.stdout {
            out.push(Box::new(FileSink::stdout().map_err(RecordError::Stdout)?));
        }
        if out.is_empty() {
            return Ok(None);
        }
        let stream = rerun::RecordingStreamBuilder::new(APP_ID)
            .recording_id(id)
            .with_blueprint(blueprint::blueprint(contents))
            .set_sinks(out)
            .map_err(RecordError::Open)?;
        Ok(Some(Recording { stream }))
    }

    /// Logs `value` at `path`, `at` the given time: built here into a chunk of one row and
    /// sent with `send_chunk`, which bypasses Rerun's batcher, so the sinks receive the chunks
    /// in call order. Rows left to the batcher would be grouped per entity on a flush and
    /// split by timeline set in a map keyed by a hash seeded at random per process: an
    /// entity's static and temporal rows of one flush would come out in either order from
    /// run to run.
    pub(super) fn log(&self, path: impl Into<EntityPath>, at: At, value: &dyn AsComponents) -> Result<(), RecordError> {
        let path = path.into();
        let time = match at {
            At::Static => TimePoint::default(),
            At::Slice(sigma_deg) => TimePoint::from([(TIMELINE, TimeCell::from_sequence(sigma_deg))]),
        };
        let chunk = Chunk::builder(path.clone())
            .with_archetype(RowId::new(), time, value)
            .build()
            .map_err(|source| RecordError::Log { path, source })?;
        self.stream.send_chunk(chunk);
        Ok(())
    }

    /// Waits until everything logged so far has reached the sinks.
    pub fn flush(&self) -> Result<(), RecordError> {
        self.stream.flush_blocking().map_err(RecordError::Write)
    }

    /// Flushes and closes the recording: a file is complete (its footer written) only then.
    pub fn close(self) -> Result<(), RecordError> {
        self.flush()?;
        drop(self.stream);
        Ok(())
    }
}

fn parse_url(url: &str) -> Result<rerun::external::re_uri::ProxyUri, RecordError> {
    url.parse().map_err(|source| RecordError::ViewerUrl { url: url.to_owned(), source })
}
