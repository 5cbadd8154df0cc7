//! The recording's sinks (file, new viewer, running viewer, stdout), and how each log call
//! reaches them: see [`Recording::log`].

use super::encoded::{Encoded, EncodedSink};
use super::viewer::{Viewer, ViewerSink};
use super::{APP_ID, SAMPLE_TIMELINE, TIMELINE, blueprint};
use rerun::log::{Chunk, ChunkError, RowId};
use rerun::sink::{LogSink, SinkFlushError};
use rerun::{AsComponents, EntityPath, RecordingStream, RecordingStreamError, TimeCell, TimePoint};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// What can go wrong opening or writing the recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("--stdout would write binary data to a terminal: pipe it, e.g. `rotacc --stdout | rerun -`")]
    StdoutIsATerminal,
    #[error("cannot write the recording {}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    #[error("cannot stream the recording to stdout: its reader is gone (the pipe was closed)")]
    StdoutClosed,
    #[error("cannot stream the recording to stdout")]
    Stdout(#[source] std::io::Error),
    /// With the first line of the SDK's reason (the rest is installation advice).
    #[error("cannot start a Rerun viewer (is `rerun` on PATH?): {0}")]
    Spawn(String),
    #[error("invalid viewer URL {url:?}")]
    ViewerUrl { url: String, source: rerun::external::re_uri::Error },
    #[error("cannot stream to the viewer at {url}: {why}")]
    Viewer { url: String, why: String },
    #[error("cannot open the recording")]
    Open(#[source] RecordingStreamError),
    #[error("cannot log {path}")]
    Log { path: EntityPath, source: ChunkError },
    #[error("cannot write the recording")]
    Flush(#[source] SinkFlushError),
}

/// Where the recording goes.
#[derive(Debug)]
pub struct Sinks<'a> {
    /// A file open for writing, and the name its failures are reported by.
    pub file: Option<(std::fs::File, &'a Path)>,
    /// A new viewer, started from PATH.
    pub spawn: bool,
    /// A running viewer at this URL.
    pub connect: Option<&'a str>,
    /// Stdout, which must not be a terminal.
    pub stdout: bool,
    /// How long a viewer may take to answer, to take data or to close before it is given up.
    pub viewer_timeout: Duration,
}

/// Where an encoded byte stream goes, as its failures name it.
enum Bytes {
    File(PathBuf),
    Stdout,
}

impl Bytes {
    fn error(&self, source: std::io::Error) -> RecordError {
        match self {
            Bytes::File(path) => RecordError::Write { path: path.clone(), source },
            Bytes::Stdout if source.kind() == std::io::ErrorKind::BrokenPipe => RecordError::StdoutClosed,
            Bytes::Stdout => RecordError::Stdout(source),
        }
    }
}

/// The outcome of a recording closed without an error of its own (see [`Recording::close`]).
#[derive(Debug)]
pub struct Closed {
    /// The first viewer that failed ([`RecordError::Viewer`]); the file and stdout are complete all the same.
    pub viewer_failure: Option<RecordError>,
}

/// When a logged value holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// Always.
    Static,
    /// At this time of the timeline `sigma_deg`.
    Slice(i64),
    /// At this sample of a measurement (timeline `sample`).
    Sample(i64),
}

impl At {
    fn time_point(self) -> TimePoint {
        match self {
            At::Static => TimePoint::default(),
            At::Slice(sigma_deg) => TimePoint::from([(TIMELINE, TimeCell::from_sequence(sigma_deg))]),
            At::Sample(k) => TimePoint::from([(SAMPLE_TIMELINE, TimeCell::from_sequence(k))]),
        }
    }
}

/// An open recording.
pub struct Recording {
    stream: RecordingStream,
    encoded: Vec<(Bytes, Arc<Encoded>)>,
    viewers: Vec<Arc<Viewer>>,
    /// The subtree every path is logged under, `designs/<name>` while one design of several is
    /// logged ([`Recording::in_scope`]); none otherwise.
    scope: std::sync::Mutex<Option<EntityPath>>,
}

impl Recording {
    /// Opens the recording `id` on `sinks`, laid out for `contents`; `None` when there is no sink.
    pub fn open(sinks: Sinks, id: &str, contents: &blueprint::Contents) -> Result<Option<Self>, RecordError> {
        if sinks.stdout && std::io::stdout().is_terminal() {
            return Err(RecordError::StdoutIsATerminal);
        }
        let mut encoded = Vec::new();
        if let Some((file, path)) = sinks.file {
            let bytes = Bytes::File(path.to_path_buf());
            encoded.push((Encoded::new(Box::new(file)).map_err(|e| bytes.error(e))?, bytes));
        }
        if sinks.stdout {
            let stdout = Encoded::new(Box::new(std::io::stdout())).map_err(|e| Bytes::Stdout.error(e))?;
            encoded.push((stdout, Bytes::Stdout));
        }
        let mut viewers = Vec::new();
        let mut urls = Vec::new();
        if sinks.spawn {
            let viewer = rerun::spawn(&rerun::SpawnOptions::default())
                .map_err(|e| RecordError::Spawn(e.to_string().lines().next().unwrap_or_default().trim().to_owned()))?;
            urls.push(format!("rerun+http://127.0.0.1:{}/proxy", viewer.port));
        }
        urls.extend(sinks.connect.map(str::to_owned));
        for url in &urls {
            let viewer = Viewer::start(url, parse_url(url)?, sinks.viewer_timeout)
                .map_err(|e| RecordError::Viewer { url: url.clone(), why: e.to_string() })?;
            viewers.push(viewer);
        }
        let mut out: Vec<Box<dyn LogSink>> = Vec::new();
        out.extend(encoded.iter().map(|(e, _)| Box::new(EncodedSink(e.clone())) as Box<dyn LogSink>));
        out.extend(viewers.iter().map(|v| Box::new(ViewerSink(v.clone())) as Box<dyn LogSink>));
        if out.is_empty() {
            return Ok(None);
        }
        let stream = rerun::RecordingStreamBuilder::new(APP_ID)
            .recording_id(id)
            .with_blueprint(blueprint::blueprint(contents))
            .set_sinks(out)
            .map_err(RecordError::Open)?;
        let encoded = encoded.into_iter().map(|(e, b)| (b, e)).collect();
        Ok(Some(Recording { stream, encoded, viewers, scope: std::sync::Mutex::new(None) }))
    }

    /// Logs `value` at `path`, `at` the given time: built here into a chunk of one row and
    /// sent with `send_chunk`, which bypasses Rerun's batcher, so the sinks receive the chunks
    /// in call order. Rows left to the batcher would be grouped per entity on a flush and
    /// split by timeline set in a map keyed by a hash seeded at random per process: an
    /// entity's static and temporal rows of one flush would come out in either order from
    /// run to run.
    pub(super) fn log(&self, path: impl Into<EntityPath>, at: At, value: &dyn AsComponents) -> Result<(), RecordError> {
        let path = path.into();
        let scope = self.scope.lock().unwrap_or_else(|p| p.into_inner()).clone();
        let path = match scope {
            Some(scope) if !path.is_reserved() => scope.join(&path),
            _ => path,
        };
        let chunk = Chunk::builder(path.clone())
            .with_archetype(RowId::new(), at.time_point(), value)
            .build()
            .map_err(|source| RecordError::Log { path, source })?;
        self.stream.send_chunk(chunk);
        Ok(())
    }

    /// Logs `rows` at `path` as one chunk, each row at its time: for many values of one entity
    /// (a measurement's samples), which one chunk a row would bloat.
    pub(super) fn log_rows<'v>(
        &self,
        path: impl Into<EntityPath>,
        rows: impl IntoIterator<Item = (At, &'v dyn AsComponents)>,
    ) -> Result<(), RecordError> {
        let path = path.into();
        let mut builder = Chunk::builder(path.clone());
        for (at, value) in rows {
            builder = builder.with_archetype(RowId::new(), at.time_point(), value);
        }
        let chunk = builder.build().map_err(|source| RecordError::Log { path, source })?;
        self.stream.send_chunk(chunk);
        Ok(())
    }

    /// Runs `f` with every path logged under `scope` (`None`: at the root).
    pub fn in_scope<T>(&self, scope: Option<&str>, f: impl FnOnce() -> T) -> T {
        let set = |s: Option<EntityPath>| *self.scope.lock().unwrap_or_else(|p| p.into_inner()) = s;
        set(scope.map(EntityPath::from));
        let out = f();
        set(None);
        out
    }

    /// Waits until everything logged so far has been written: the first failed write to the
    /// file or stdout, if any. A viewer's failure is not one (see [`Recording::viewer_failure`]).
    pub fn flush(&self) -> Result<(), RecordError> {
        let flushed = self.stream.flush_blocking();
        // The sinks' own errors first: they say what failed.
        for (bytes, e) in &self.encoded {
            e.check().map_err(|source| bytes.error(source))?;
        }
        flushed.map_err(RecordError::Flush)
    }

    /// The first viewer that streaming failed to, and why.
    pub fn viewer_failure(&self) -> Option<RecordError> {
        self.viewers.iter().find_map(|v| v.failure().map(|why| viewer_error(v, why)))
    }

    /// Flushes and closes the recording: the file and stdout are complete (their footers
    /// written and flushed) only if this returns `Ok`; the viewers are waited for, at most
    /// their timeout each.
    pub fn close(self) -> Result<Closed, RecordError> {
        self.flush()?;
        drop(self.stream);
        for (bytes, e) in &self.encoded {
            e.finish().map_err(|source| bytes.error(source))?;
        }
        let mut viewer_failure = None;
        for v in &self.viewers {
            if let Err(why) = v.close() {
                viewer_failure.get_or_insert(viewer_error(v, why));
            }
        }
        Ok(Closed { viewer_failure })
    }
}

fn viewer_error(viewer: &Viewer, why: String) -> RecordError {
    RecordError::Viewer { url: viewer.url().to_owned(), why }
}

fn parse_url(url: &str) -> Result<rerun::external::re_uri::ProxyUri, RecordError> {
    url.parse().map_err(|source| RecordError::ViewerUrl { url: url.to_owned(), source })
}
