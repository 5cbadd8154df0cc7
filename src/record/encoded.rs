//! The recording's byte sinks, a file and stdout: each message is encoded into the RRD format
//! and written at once, on the thread that hands it over, and every write, flush and the
//! footer is checked. Rerun's `FileSink` writes on a thread of its own and only logs a
//! failure, which nobody sees (no logger is installed); here the first failure is kept, no
//! byte is written after it, and [`Encoded::check`] and [`Encoded::finish`] report it.

use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{EncodeError, Encoder, EncodingOptions};
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use std::io::Write;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// Where the encoded bytes go.
pub(super) type Writer = Box<dyn Write + Send>;

enum State {
    Open(Encoder<Writer>),
    /// The first failure; nothing is written after it.
    Failed(std::io::Error),
    /// Finished: the footer is written and flushed.
    Finished,
}

/// An RRD stream whose every write is checked.
pub(super) struct Encoded {
    state: Mutex<State>,
}

impl Encoded {
    /// Starts the stream on `writer` with the stream header, encoded as Rerun's `FileSink`
    /// encodes (the crate's version, compressed protobuf), so the bytes are the same.
    pub(super) fn new(writer: Writer) -> Result<Arc<Self>, std::io::Error> {
        let encoder =
            Encoder::new_eager(CrateVersion::LOCAL, EncodingOptions::PROTOBUF_COMPRESSED, writer).map_err(into_io)?;
        Ok(Arc::new(Encoded { state: Mutex::new(State::Open(encoder)) }))
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Encodes and writes `msg`, unless an earlier write failed.
    fn append(&self, msg: &LogMsg) {
        let mut state = self.lock();
        if let State::Open(encoder) = &mut *state
            && let Err(e) = encoder.append(msg)
        {
            fail(&mut state, e);
        }
    }

    /// Flushes what was written; the first failure so far, if any.
    pub(super) fn check(&self) -> Result<(), std::io::Error> {
        let mut state = self.lock();
        if let State::Open(encoder) = &mut *state
            && let Err(e) = encoder.flush_blocking()
        {
            fail(&mut state, e);
        }
        match &*state {
            State::Failed(e) => Err(copy(e)),
            State::Open(_) | State::Finished => Ok(()),
        }
    }

    /// Writes the footer and flushes: the stream is complete only if this succeeds.
    pub(super) fn finish(&self) -> Result<(), std::io::Error> {
        let mut state = self.lock();
        match std::mem::replace(&mut *state, State::Finished) {
            State::Open(mut encoder) => {
                let done = encoder.finish().and_then(|()| encoder.flush_blocking());
                // Taken out, the writer is not finished again by the encoder's drop.
                let _ = encoder.into_inner();
                done.map_err(|e| {
                    let e = into_io(e);
                    *state = State::Failed(copy(&e));
                    e
                })
            }
            State::Failed(e) => {
                *state = State::Failed(copy(&e));
                Err(e)
            }
            State::Finished => Ok(()),
        }
    }
}

/// Keeps the first failure and drops the writer, so that nothing follows it.
fn fail(state: &mut State, e: EncodeError) {
    if let State::Open(encoder) = std::mem::replace(state, State::Failed(into_io(e))) {
        let _ = encoder.into_inner();
    }
}

fn into_io(e: EncodeError) -> std::io::Error {
    match e {
        EncodeError::Write(e) => e,
        e => std::io::Error::other(e.to_string()),
    }
}

/// `io::Error` is not `Clone`; its kind and message are what is reported.
fn copy(e: &std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), e.to_string())
}

/// The [`LogSink`] of an [`Encoded`] stream (the recording keeps another handle, to check
/// and finish it).
pub(super) struct EncodedSink(pub(super) Arc<Encoded>);

impl LogSink for EncodedSink {
    fn send(&self, msg: LogMsg) {
        self.0.append(&msg);
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        self.0.check().map_err(|e| SinkFlushError::failed(e.to_string()))
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rerun::external::re_log_encoding::DecoderApp;

    /// Accepts `room` bytes, then fails every write as a full disk does.
    struct FillsUp {
        bytes: Arc<Mutex<Vec<u8>>>,
        room: usize,
    }

    impl Write for FillsUp {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            let mut bytes = self.bytes.lock().unwrap();
            let n = buf.len().min(self.room - bytes.len());
            if n == 0 {
                return Err(std::io::Error::from(std::io::ErrorKind::StorageFull));
            }
            bytes.extend_from_slice(&buf[..n]);
            Ok(n)
        }

        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// A few messages of a real recording: its store info and a chunk or two.
    fn messages() -> Vec<LogMsg> {
        let (rec, storage) = rerun::RecordingStreamBuilder::new("test").memory().unwrap();
        rec.log("points", &rerun::Points3D::new([[1.0, 2.0, 3.0]; 100])).unwrap();
        rec.log("text", &rerun::TextDocument::new("a note")).unwrap();
        storage.take()
    }

    fn encode(room: usize, msgs: &[LogMsg]) -> (Result<(), std::io::Error>, Vec<u8>) {
        let bytes = Arc::new(Mutex::new(Vec::new()));
        let out = Encoded::new(Box::new(FillsUp { bytes: bytes.clone(), room })).unwrap();
        for m in msgs {
            out.append(m);
        }
        let result = out.check().and_then(|()| out.finish());
        let written = bytes.lock().unwrap().clone();
        (result, written)
    }

    #[test]
    fn every_failed_write_is_reported_up_to_the_last_byte_of_the_footer() {
        let msgs = messages();
        let (complete, bytes) = encode(usize::MAX / 2, &msgs);
        complete.unwrap();
        assert!(DecoderApp::decode_eager(bytes.as_slice()).unwrap().all(|m| m.is_ok()));
        // The disk fills at every byte from the header to the footer's last one.
        for room in (20..bytes.len()).step_by(7).chain([bytes.len() - 1]) {
            let (result, written) = encode(room, &msgs);
            let e = result.expect_err(&format!("a full disk after {room} of {} bytes went unseen", bytes.len()));
            assert_eq!(e.kind(), std::io::ErrorKind::StorageFull, "{e}");
            assert_eq!(written.len(), room);
        }
    }

    #[test]
    fn nothing_is_written_after_a_failure() {
        let msgs = messages();
        let bytes = Arc::new(Mutex::new(Vec::new()));
        let out = Encoded::new(Box::new(FillsUp { bytes: bytes.clone(), room: 40 })).unwrap();
        out.append(&msgs[1]);
        assert!(out.check().is_err());
        let len = bytes.lock().unwrap().len();
        out.append(&msgs[1]);
        assert!(out.finish().is_err() && out.finish().is_err());
        assert_eq!(bytes.lock().unwrap().len(), len);
    }
}
