//! Streaming to a viewer (`--spawn`, `--connect`) without ever waiting on it for longer than
//! a timeout. Rerun's `GrpcSink` blocks its caller while its queue is full and its flush
//! and drop can wait forever on a server that accepts a connection but never reads or
//! answers; the recording stream hands every message to all its sinks on one thread, so such
//! a viewer would stall the file too. Here the `GrpcSink` lives on a thread of its own
//! behind a short queue: a viewer that takes no data, cannot be reached or fails within the
//! timeout is given up, its failure kept for [`Viewer::failure`], and the other sinks go on.

use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Messages queued for the viewer's thread beyond what the `GrpcSink` itself queues.
const QUEUE: usize = 16;

enum Command {
    Send(LogMsg),
    Flush(SyncSender<Result<(), SinkFlushError>>),
    /// Drops the `GrpcSink`, which ends the stream and waits for the viewer's answer.
    Close(SyncSender<()>),
}

/// A viewer being streamed to.
pub(super) struct Viewer {
    url: String,
    timeout: Duration,
    queue: SyncSender<Command>,
    /// For its connection state; taken at [`Viewer::close`], so that the thread drops the last one.
    grpc: Mutex<Option<Arc<GrpcSink>>>,
    failure: Mutex<Option<String>>,
}

impl Viewer {
    /// Starts streaming to the viewer at `uri`, named `url` in messages.
    pub(super) fn start(
        url: &str,
        uri: rerun::external::re_uri::ProxyUri,
        timeout: Duration,
    ) -> std::io::Result<Arc<Self>> {
        let grpc = Arc::new(GrpcSink::new(uri));
        let (queue, commands) = std::sync::mpsc::sync_channel(QUEUE);
        let worker = grpc.clone();
        // Never joined: a thread blocked on a viewer that reads nothing is left to the end of the process.
        std::thread::Builder::new().name("rotacc_viewer".into()).spawn(move || serve(worker, &commands, timeout))?;
        Ok(Arc::new(Viewer {
            url: url.to_owned(),
            timeout,
            queue,
            grpc: Mutex::new(Some(grpc)),
            failure: Mutex::new(None),
        }))
    }

    /// The URL streamed to.
    pub(super) fn url(&self) -> &str {
        &self.url
    }

    /// Why streaming stopped, if it did; also notices a viewer that cannot be reached.
    pub(super) fn failure(&self) -> Option<String> {
        match self.status() {
            Some(GrpcSinkConnectionState::Connecting { started }) if started.elapsed() > self.timeout => {
                self.fail(self.unreachable());
            }
            Some(GrpcSinkConnectionState::Disconnected(Ok(()))) => self.fail("the viewer closed the connection".into()),
            Some(GrpcSinkConnectionState::Disconnected(Err(e))) => self.fail(format!("the connection failed: {e}")),
            _ => {}
        }
        self.failure.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    fn status(&self) -> Option<GrpcSinkConnectionState> {
        self.grpc.lock().unwrap_or_else(|e| e.into_inner()).as_ref().map(|g| g.status())
    }

    fn unreachable(&self) -> String {
        format!("no connection within {} (is a viewer running there?)", seconds(self.timeout))
    }

    /// Why the viewer's queue stayed full for the whole timeout.
    fn stalled(&self) -> String {
        match self.status() {
            Some(GrpcSinkConnectionState::Connecting { .. }) => self.unreachable(),
            _ => format!("the viewer took no data for {}", seconds(self.timeout)),
        }
    }

    /// Keeps the first failure.
    fn fail(&self, why: String) {
        self.failure.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(why);
    }

    /// Queues `command`, waiting at most the timeout for room; `false` if the viewer is given up.
    fn submit(&self, mut command: Command) -> bool {
        if self.failure().is_some() {
            return false;
        }
        let deadline = Instant::now() + self.timeout;
        loop {
            match self.queue.try_send(command) {
                Ok(()) => return true,
                Err(TrySendError::Full(c)) if Instant::now() < deadline => {
                    command = c;
                    std::thread::sleep(Duration::from_millis(1));
                }
                Err(TrySendError::Full(_)) => {
                    self.fail(self.stalled());
                    return false;
                }
                Err(TrySendError::Disconnected(_)) => {
                    self.fail("the viewer's stream ended".into());
                    return false;
                }
            }
        }
    }

    /// Sends `command` with a reply channel and waits for the reply, at most the timeout.
    fn request<T>(&self, command: impl FnOnce(SyncSender<T>) -> Command, what: &str) -> Option<T> {
        let (reply, answer) = std::sync::mpsc::sync_channel(1);
        if !self.submit(command(reply)) {
            return None;
        }
        // The thread's own flush waits up to the timeout, after the messages queued before it.
        let answer = answer.recv_timeout(2 * self.timeout + Duration::from_secs(1)).ok();
        if answer.is_none() {
            self.fail(format!("the viewer did not {what} within {}", seconds(self.timeout)));
        }
        answer
    }

    /// Waits until the viewer has everything and has closed the stream: `Err` with the reason
    /// if it has not within the timeouts.
    pub(super) fn close(&self) -> Result<(), String> {
        match self.request(Command::Flush, "take all data") {
            Some(Err(SinkFlushError::Timeout)) => self.fail(self.stalled()),
            Some(Err(e)) => self.fail(e.to_string()),
            Some(Ok(())) | None => {}
        }
        self.grpc.lock().unwrap_or_else(|e| e.into_inner()).take();
        if self.failure().is_none() {
            self.request(Command::Close, "close the stream");
        }
        self.failure.lock().unwrap_or_else(|e| e.into_inner()).clone().map_or(Ok(()), Err)
    }
}

impl Drop for Viewer {
    /// Dropping a `GrpcSink` waits for the viewer to answer, possibly forever: if this handle
    /// holds the last one (a run that failed before [`Viewer::close`]), it goes on a thread
    /// of its own, left to the end of the process.
    fn drop(&mut self) {
        if let Some(grpc) = self.grpc.get_mut().unwrap_or_else(|e| e.into_inner()).take() {
            let _ = std::thread::Builder::new().name("rotacc_viewer_drop".into()).spawn(move || drop(grpc));
        }
    }
}

/// The viewer's thread: hands the queued messages to the `GrpcSink`, in order.
fn serve(grpc: Arc<GrpcSink>, commands: &Receiver<Command>, timeout: Duration) {
    let mut grpc = Some(grpc);
    while let Ok(command) = commands.recv() {
        let Some(sink) = &grpc else { return };
        match command {
            Command::Send(msg) => sink.send(msg),
            Command::Flush(reply) => {
                let _ = reply.send(sink.flush_blocking(timeout));
            }
            Command::Close(reply) => {
                grpc = None;
                let _ = reply.send(());
            }
        }
    }
}

fn seconds(t: Duration) -> String {
    format!("{} s", t.as_secs_f64())
}

/// The [`LogSink`] of a [`Viewer`] (the recording keeps another handle, to check and close it).
pub(super) struct ViewerSink(pub(super) Arc<Viewer>);

impl LogSink for ViewerSink {
    fn send(&self, msg: LogMsg) {
        self.0.submit(Command::Send(msg));
    }

    /// Never fails: a viewer's failure is not the recording's, and is reported by [`Viewer::failure`].
    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        Ok(())
    }

    fn default_batcher_config(&self) -> rerun::log::ChunkBatcherConfig {
        rerun::log::ChunkBatcherConfig::LOW_LATENCY
    }
}
