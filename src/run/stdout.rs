//! Watching stdout while the recording streams to it: a reader that goes away (`| head`, a
//! viewer closed) ends the run at once, not at the next write, which may be a whole slice's
//! computation away.

use rustix::event::{PollFd, PollFlags, poll};

/// Starts watching stdout if it is a pipe or a socket (nothing else has a reader to lose).
pub fn watch() {
    let stdout = std::io::stdout();
    let kind = rustix::fs::fstat(&stdout).map(|s| rustix::fs::FileType::from_raw_mode(s.st_mode));
    if !matches!(kind, Ok(rustix::fs::FileType::Fifo | rustix::fs::FileType::Socket)) {
        return;
    }
    let _ = std::thread::Builder::new().name("rotacc_stdout".into()).spawn(move || {
        loop {
            // No event asked for: poll reports only an error or a hang-up, when the reader is gone.
            let mut fds = [PollFd::new(&stdout, PollFlags::empty())];
            match poll(&mut fds, None) {
                Ok(_) if fds[0].revents().intersects(PollFlags::ERR | PollFlags::HUP) => {
                    super::interrupt::on_stdout_closed();
                    return;
                }
                Ok(_) | Err(rustix::io::Errno::INTR) => {}
                Err(_) => return,
            }
        }
    });
}
