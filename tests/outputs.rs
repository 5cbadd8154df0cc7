//! The outputs as a user meets them: every output checked before anything is computed,
//! staged completely and put in place together; a failed write (a full disk, a closed pipe)
//! or a signal never replaces an earlier result; a viewer that fails or never answers does
//! not stop the file. Every run here has a deadline: a hang fails the test.

use assert_cmd::cargo::cargo_bin;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// A small run: one slice of 5 x 5 pixels, quiet.
const SMALL: [&str; 5] = ["-q", "--pixels", "5", "--sigma", "0"];
/// A run of minutes, long enough to be interrupted or to notice a late check, short enough
/// not to be announced (see `a_run_of_days_says_so_before_it_starts`).
const LONG: [&str; 7] = ["-q", "--method", "grid", "--samples", "61", "--sigma", "0"];

fn rotacc(args: &[&str]) -> Command {
    let mut c = Command::new(cargo_bin("rotacc"));
    c.args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    c
}

struct Finished {
    status: ExitStatus,
    stdout: Vec<u8>,
    stderr: String,
}

/// Waits for `child` at most `limit`; kills it and fails the test if it is still running.
fn wait(mut child: Child, limit: Duration) -> Finished {
    let out = child.stdout.take();
    let err = child.stderr.take();
    let stdout = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = out.map(|mut o| o.read_to_end(&mut b));
        b
    });
    let stderr = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.map(|mut e| e.read_to_string(&mut s));
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("still running after {limit:?}: it hangs, or checks too late");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Finished { status, stdout: stdout.join().unwrap(), stderr: stderr.join().unwrap() }
}

fn run(args: &[&str], limit: Duration) -> Finished {
    wait(rotacc(args).spawn().unwrap(), limit)
}

fn one_line(f: &Finished) -> &str {
    assert_eq!(f.stderr.trim_end().lines().count(), 1, "one line on stderr: {:?}", f.stderr);
    f.stderr.trim_end()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    n.sort();
    n
}

fn no_temporary(dir: &Path) {
    let n = names(dir);
    assert!(!n.iter().any(|n| n.contains(".partial") || n.ends_with(".old")), "a temporary was left: {n:?}");
}

/// A directory with `keep.rrd` and `keep.json` holding "earlier".
fn earlier() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, json) = (dir.path().join("keep.rrd"), dir.path().join("keep.json"));
    std::fs::write(&rrd, b"earlier").unwrap();
    std::fs::write(&json, b"earlier").unwrap();
    (dir, rrd, json)
}

fn is_earlier(p: &Path) -> bool {
    std::fs::read(p).unwrap() == b"earlier"
}

#[test]
fn outputs_that_are_the_same_file_are_refused_before_computing() {
    let (dir, rrd, _) = earlier();
    std::fs::hard_link(&rrd, dir.path().join("hard.rrd")).unwrap();
    std::os::unix::fs::symlink("keep.rrd", dir.path().join("soft.rrd")).unwrap();
    let d = s(dir.path());
    for (o, summary) in [
        (format!("{d}/new.rrd"), format!("{d}/new.rrd")),
        (format!("{d}/new.rrd"), format!("{d}/./new.rrd")),
        (format!("{d}/keep.rrd"), format!("{d}/hard.rrd")),
        (format!("{d}/keep.rrd"), format!("{d}/soft.rrd")),
    ] {
        let f = run(&[&LONG[..], &["-o", &o, "--summary", &summary]].concat(), Duration::from_secs(10));
        assert_eq!(f.status.code(), Some(2), "{}", f.stderr);
        assert!(one_line(&f).ends_with("are the same file"), "{}", f.stderr);
    }
    // A file that is this run's stdout (a pipe here), as /dev/stdout is, with --stdout.
    std::os::unix::fs::symlink("/proc/self/fd/1", dir.path().join("stdout")).unwrap();
    let f = run(
        &[&SMALL[..], &["--no-file", "--stdout", "--summary", &format!("{d}/stdout")]].concat(),
        Duration::from_secs(10),
    );
    assert_eq!(f.status.code(), Some(2), "{}", f.stderr);
    assert!(one_line(&f).ends_with("and --stdout are the same file"), "{}", f.stderr);
    assert!(f.stdout.is_empty());
    assert!(is_earlier(&rrd));
    assert_eq!(names(dir.path()), ["hard.rrd", "keep.json", "keep.rrd", "soft.rrd", "stdout"]);
    // The export is one of the outputs: the same file as the recording or the summary is refused.
    for (first, second) in [("-o", "--export"), ("--summary", "--export")] {
        let f = run(
            &[&LONG[..], &[first, &format!("{d}/x"), second, &format!("{d}/./x")]].concat(),
            Duration::from_secs(10),
        );
        assert_eq!(f.status.code(), Some(2), "{}", f.stderr);
        assert!(one_line(&f).ends_with("are the same file") && one_line(&f).contains("--export"), "{}", f.stderr);
    }
    let f = run(&[&LONG[..], &["--export", d]].concat(), Duration::from_secs(10));
    assert_eq!(f.status.code(), Some(2), "{}", f.stderr);
    assert!(one_line(&f).ends_with("it is a directory"), "{}", f.stderr);
}

#[test]
fn output_paths_are_checked_before_computing() {
    let (dir, rrd, json) = earlier();
    let d = s(dir.path());
    for (o, needle) in [
        (d.to_string(), "it is a directory".to_string()),
        (format!("{d}/name/"), "a path ending in / names a directory, not a file".into()),
        (format!("{d}/keep.json/x.rrd"), format!("{d}/keep.json is not a directory")),
        (format!("{d}/missing/x.rrd"), format!("directory {d}/missing does not exist")),
    ] {
        for args in [["-o", &o, "--summary", s(&json)], ["-o", s(&rrd), "--summary", &o]] {
            let f = run(&[&LONG[..], &args].concat(), Duration::from_secs(10));
            assert_eq!(f.status.code(), Some(2), "{args:?}: {}", f.stderr);
            assert!(one_line(&f).contains(&needle), "{args:?}: {}", f.stderr);
        }
    }
    let f = run(&[&LONG[..], &["-o", s(&rrd), "--summary", ".."]].concat(), Duration::from_secs(10));
    assert!(f.status.code() == Some(2) && one_line(&f).contains("not a file name"), "{}", f.stderr);
    assert!(is_earlier(&rrd) && is_earlier(&json));
    no_temporary(dir.path());
}

/// A character device `major:minor` like /dev/`name`, made in `dir` where that is allowed
/// (root), so that a run that wrongly replaced it would not replace the machine's; else
/// /dev/`name` itself, which no other user can replace.
fn device(dir: &Path, name: &str, major: u32, minor: u32) -> PathBuf {
    let own = dir.join(name);
    let made = Command::new("mknod")
        .args([s(&own), "c", &major.to_string(), &minor.to_string()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if made { own } else { Path::new("/dev").join(name) }
}

#[test]
fn a_failing_summary_replaces_no_recording() {
    let (dir, rrd, _) = earlier();
    let devices = tempfile::tempdir().unwrap();
    let full = device(devices.path(), "full", 1, 7);
    // /proc takes no new file, even from root; a full device is a full disk; both fail late
    // enough (creating the temporary, writing the summary) to catch a recording renamed early.
    for summary in [Path::new("/proc/rotacc-summary.json"), &full] {
        let f = run(&[&SMALL[..], &["-o", s(&rrd), "--summary", s(summary)]].concat(), Duration::from_secs(20));
        assert_eq!(f.status.code(), Some(1), "{summary:?}: {}", f.stderr);
        assert!(one_line(&f).starts_with(&format!("rotacc: cannot write {}", summary.display())), "{}", f.stderr);
        assert!(is_earlier(&rrd), "--summary {summary:?} failed after the recording was replaced");
    }
    let f = run(&[&SMALL[..], &["-o", s(&full)]].concat(), Duration::from_secs(20));
    assert_eq!(f.status.code(), Some(1));
    let message = format!("cannot write the recording {}: No space left on device", full.display());
    assert!(one_line(&f).contains(&message), "{}", f.stderr);
    assert!(std::fs::metadata(&full).unwrap().file_type().is_char_device());
    no_temporary(dir.path());
}

/// A tmpfs of `size` mounted on a new directory, unmounted when dropped; `None` where
/// mounting is not allowed (not root).
struct Tmpfs(tempfile::TempDir);

impl Tmpfs {
    fn mount(size: &str) -> Option<Self> {
        let dir = tempfile::tempdir().unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", s(dir.path())])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        mounted.then_some(Tmpfs(dir))
    }

    fn path(&self) -> &Path {
        self.0.path()
    }

    /// Fills the file system until `free` bytes are left.
    fn leave_free(&self, free: u64) {
        let filler = self.path().join("filler");
        let _ = std::fs::remove_file(&filler);
        let avail = rotacc::run::estimate::free_space(self.path()).unwrap() as u64;
        std::fs::write(&filler, vec![0u8; avail.saturating_sub(free) as usize]).unwrap();
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.path()).status();
    }
}

#[test]
fn a_full_disk_fails_the_run_at_any_byte_and_keeps_the_earlier_recording() {
    let Some(fs) = Tmpfs::mount("8m") else {
        eprintln!("cannot mount a tmpfs here: the full-disk cases are covered by record::encoded's unit tests");
        return;
    };
    let good = fs.path().join("good.rrd");
    let f = run(&["-q", "-o", s(&good)], Duration::from_secs(30));
    assert!(f.status.success());
    let size = std::fs::metadata(&good).unwrap().len();
    std::fs::remove_file(&good).unwrap();
    let out = fs.path().join("out.rrd");
    // Short by a page (the footer) to a few slices' maps (the run's middle).
    for short in [1u64, 4096, 12_000, 40_000, 100_000, 200_000] {
        std::fs::write(&out, b"earlier").unwrap();
        fs.leave_free(size - short);
        let f = run(&["-q", "-o", s(&out)], Duration::from_secs(30));
        assert_eq!(f.status.code(), Some(1), "{short} bytes short: {}", f.stderr);
        assert!(one_line(&f).contains("No space left on device"), "{}", f.stderr);
        assert!(is_earlier(&out), "{short} bytes short: the earlier recording was replaced");
        no_temporary(fs.path());
    }
    // The summary on the full disk, the recording elsewhere: neither is replaced.
    let (dir, rrd, _) = earlier();
    let summary = fs.path().join("s.json");
    std::fs::write(&summary, b"earlier").unwrap();
    fs.leave_free(0);
    let f = run(&[&SMALL[..], &["-o", s(&rrd), "--summary", s(&summary)]].concat(), Duration::from_secs(30));
    assert_eq!(f.status.code(), Some(1), "{}", f.stderr);
    assert!(one_line(&f).contains("No space left on device"), "{}", f.stderr);
    assert!(is_earlier(&rrd) && is_earlier(&summary));
    no_temporary(dir.path());
    no_temporary(fs.path());
}

#[test]
fn a_recording_that_cannot_fit_is_refused_before_computing() {
    let args = ["--pixels", "2001", "--sigma", "0:1:720", "--mode", "all", "--compare", "-q", "-o"];
    let tmpfs = Tmpfs::mount("1m");
    let dir = tempfile::tempdir().unwrap();
    let place = tmpfs.as_ref().map_or(dir.path(), |t| t.path());
    // About 400 GB: refused wherever less is free, which the tmpfs guarantees.
    if rotacc::run::estimate::free_space(place).unwrap() > 3.5e11 {
        eprintln!("{} has room for 400 GB: nothing to refuse", place.display());
        return;
    }
    let f = run(&[&args[..], &[s(&place.join("huge.rrd"))]].concat(), Duration::from_secs(20));
    assert_eq!(f.status.code(), Some(1));
    assert!(one_line(&f).contains("the recording would take about 4"), "{}", f.stderr);
    assert!(names(place).is_empty());
}

#[test]
fn a_run_of_days_says_so_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.rrd");
    let args = ["-q", "--method", "grid", "--samples", "501", "--pixels", "401", "--sigma", "0", "-o", s(&out)];
    let mut child = rotacc(&args).spawn().unwrap();
    let err = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut err = std::io::BufReader::new(err);
        let mut line = String::new();
        let _ = std::io::BufRead::read_line(&mut err, &mut line);
        let _ = tx.send(line);
        let mut rest = String::new();
        let _ = err.read_to_string(&mut rest);
        rest
    });
    let line = rx.recv_timeout(Duration::from_secs(20));
    signal(&child, "INT");
    let f = wait(child, Duration::from_secs(20));
    let line = line.expect("no estimate before the run");
    assert_eq!(reader.join().unwrap(), "rotacc: interrupted; no output written\n");
    assert!(line.contains("estimated to take about") && line.contains("days"), "{line}");
    assert_eq!(f.status.code(), Some(130));
    assert!(names(dir.path()).is_empty());
}

#[test]
fn a_device_a_pipe_and_a_link_are_written_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let devices = tempfile::tempdir().unwrap();
    let null = device(devices.path(), "null", 1, 3);
    let summary = dir.path().join("s.json");
    let f = run(&[&SMALL[..], &["-o", s(&null), "--summary", s(&summary)]].concat(), Duration::from_secs(20));
    assert!(f.status.success(), "{}", f.stderr);
    assert!(std::fs::metadata(&null).unwrap().file_type().is_char_device());
    // As /dev/stdout is, a link to the process's stdout (here a pipe).
    let stdout = devices.path().join("stdout");
    std::os::unix::fs::symlink("/proc/self/fd/1", &stdout).unwrap();
    let f = run(&[&SMALL[..], &["--no-file", "--summary", s(&stdout)]].concat(), Duration::from_secs(20));
    assert!(f.status.success(), "{}", f.stderr);
    assert!(std::fs::symlink_metadata(&stdout).unwrap().file_type().is_symlink());
    let json: serde_json::Value = serde_json::from_slice(&f.stdout).unwrap();
    assert_eq!(json["parameters"]["pixels"], 5);
    // A named pipe is written in place, read as it is written.
    let fifo = dir.path().join("fifo.rrd");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap().len())
    };
    let f = run(&[&SMALL[..], &["-o", s(&fifo)]].concat(), Duration::from_secs(20));
    assert!(f.status.success(), "{}", f.stderr);
    assert!(reader.join().unwrap() > 1000);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // A link's target is replaced, the link kept, and so is the target's mode.
    let (real, link) = (dir.path().join("real.rrd"), dir.path().join("link.rrd"));
    std::fs::write(&real, b"earlier").unwrap();
    std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o604)).unwrap();
    std::os::unix::fs::symlink("real.rrd", &link).unwrap();
    let f = run(&[&SMALL[..], &["-o", s(&link)]].concat(), Duration::from_secs(20));
    assert!(f.status.success(), "{}", f.stderr);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(!is_earlier(&real));
    assert_eq!(std::fs::metadata(&real).unwrap().permissions().mode() & 0o777, 0o604);
    no_temporary(dir.path());
}

fn signal(child: &Child, name: &str) {
    assert!(Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap().success());
}

#[test]
fn sigint_sigterm_and_sighup_leave_earlier_outputs_and_no_partial_file() {
    for name in ["INT", "TERM", "HUP"] {
        let (dir, rrd, json) = earlier();
        let mut child = rotacc(&[&LONG[..], &["-o", s(&rrd), "--summary", s(&json)]].concat()).spawn().unwrap();
        let start = Instant::now();
        while !names(dir.path()).iter().any(|n| n.contains(".partial")) {
            if start.elapsed() > Duration::from_secs(20) {
                let _ = child.kill();
                panic!("no temporary file appeared");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        signal(&child, name);
        let f = wait(child, Duration::from_secs(20));
        assert_eq!(f.status.code(), Some(130), "SIG{name}: {:?} {}", f.status, f.stderr);
        assert_eq!(one_line(&f), "rotacc: interrupted; no output written");
        assert!(is_earlier(&rrd) && is_earlier(&json), "SIG{name}");
        assert_eq!(names(dir.path()), ["keep.json", "keep.rrd"], "SIG{name}");
    }
}

#[test]
fn a_signal_at_any_time_either_completes_the_run_or_changes_nothing() {
    let (dir, rrd, json) = earlier();
    let args = [&SMALL[..], &["-o", s(&rrd), "--summary", s(&json)]].concat();
    let start = Instant::now();
    assert!(run(&args, Duration::from_secs(20)).status.success());
    let length = start.elapsed().as_micros() as u64;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for k in 0..30 {
        std::fs::write(&rrd, b"earlier").unwrap();
        std::fs::write(&json, b"earlier").unwrap();
        // From the start of the run to past its end, most often at its end, where it commits.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let delay = Duration::from_micros(length * (40 + seed % 80) / 100);
        let child = rotacc(&args).spawn().unwrap();
        std::thread::sleep(delay);
        signal(&child, ["INT", "TERM", "HUP"][k % 3]);
        let f = wait(child, Duration::from_secs(20));
        let kept = is_earlier(&rrd) && is_earlier(&json);
        let replaced = !is_earlier(&rrd) && !is_earlier(&json);
        let why = format!("run {k}, signal after {delay:?}: {:?} {:?}", f.status, f.stderr);
        match f.status.code() {
            Some(0) => assert!(replaced && f.stderr.is_empty(), "{why}"),
            Some(130) if f.stderr.contains("no output written") => assert!(kept, "{why}"),
            Some(130) => assert!(replaced && one_line(&f).contains("interrupted after writing"), "{why}"),
            // Killed before the handler was installed, with nothing created yet.
            None => assert!(kept && f.status.signal().is_some(), "{why}"),
            Some(_) => panic!("{why}"),
        }
        no_temporary(dir.path());
    }
}

#[test]
fn a_closed_stdout_ends_the_run_with_one_line() {
    let mut child = rotacc(&["-q", "--no-file", "--stdout"]).spawn().unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut head = vec![0u8; 200_000];
    out.read_exact(&mut head).unwrap();
    drop(out);
    let f = wait(child, Duration::from_secs(20));
    assert_eq!(f.status.code(), Some(1), "{}", f.stderr);
    assert_eq!(one_line(&f), "rotacc: cannot stream the recording to stdout: its reader is gone (the pipe was closed)");
}

#[test]
fn a_closed_stdout_ends_a_long_run_at_once_not_after_the_slice() {
    let mut child = rotacc(&[&LONG[..], &["--no-file", "--stdout"]].concat()).spawn().unwrap();
    let mut out = child.stdout.take().unwrap();
    // Everything written before the slice (minutes of computing) is read, then the pipe closed.
    rustix::fs::fcntl_setfl(&out, rustix::fs::OFlags::NONBLOCK).unwrap();
    let (start, mut read, mut buf) = (Instant::now(), 0, vec![0u8; 1 << 16]);
    while start.elapsed() < Duration::from_millis(1500) {
        match out.read(&mut buf) {
            Ok(n) => read += n,
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
    assert!(read > 1000, "{read} bytes");
    drop(out);
    let f = wait(child, Duration::from_secs(5));
    assert_eq!(f.status.code(), Some(1), "{}", f.stderr);
    assert_eq!(one_line(&f), "rotacc: cannot stream the recording to stdout: its reader is gone (the pipe was closed)");
}

/// The file decodes completely, footer included.
fn complete(path: &Path) -> bool {
    use rerun::external::re_log_encoding::DecoderApp;
    let bytes = std::fs::read(path).unwrap();
    let Ok(mut messages) = DecoderApp::decode_eager(bytes.as_slice()) else { return false };
    messages.by_ref().all(|m| m.is_ok()) && messages.num_bytes_processed() == bytes.len() as u64
}

/// A server that accepts connections and never answers nor reads.
fn silent_server() -> (String, std::thread::JoinHandle<()>) {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("rerun+http://{}/proxy", listener.local_addr().unwrap());
    let handle = std::thread::spawn(move || {
        let mut held = Vec::new();
        listener.set_nonblocking(true).unwrap();
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(30) {
            if let Ok((c, _)) = listener.accept() {
                held.push(c);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    });
    (url, handle)
}

#[test]
fn a_viewer_that_never_answers_or_is_not_there_does_not_stop_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (out, summary) = (dir.path().join("out.rrd"), dir.path().join("s.json"));
    let (silent, _server) = silent_server();
    // A port nobody listens on: bound, then closed.
    let absent =
        format!("rerun+http://{}/proxy", std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap());
    for url in [silent, absent.clone()] {
        let args = ["-q", "--pixels", "31", "--sigma", "0,120", "--viewer-timeout", "0.5", "--connect", &url];
        let f = run(&[&args[..], &["-o", s(&out), "--summary", s(&summary)]].concat(), Duration::from_secs(15));
        assert_eq!(f.status.code(), Some(1), "{url}: {}", f.stderr);
        assert!(one_line(&f).starts_with(&format!("rotacc: cannot stream to the viewer at {url}: ")), "{}", f.stderr);
        assert!(complete(&out), "{url}: the recording was not written");
        assert!(std::fs::read_to_string(&summary).unwrap().contains("\"slices\""), "{url}: no summary");
        std::fs::remove_file(&out).unwrap();
        std::fs::remove_file(&summary).unwrap();
    }
    // With the viewer as the only output, its failure ends the run.
    let f = run(&["--no-file", "--viewer-timeout", "0.5", "--connect", &absent], Duration::from_secs(15));
    assert_eq!(f.status.code(), Some(1), "{}", f.stderr);
    assert!(one_line(&f).starts_with(&format!("rotacc: cannot stream to the viewer at {absent}: ")));
    let f = run(&[&SMALL[..], &["--connect", "localhost:9876"]].concat(), Duration::from_secs(10));
    assert_eq!(f.status.code(), Some(2));
    assert!(one_line(&f).contains("not a viewer URL"), "{}", f.stderr);
}

#[test]
fn outputs_with_names_of_up_to_255_bytes_are_written_and_replaced() {
    // The temporaries beside them repeat at most 200 bytes of the name. A name of 255 bytes (the
    // file system's limit) of two-byte characters, new and then replaced over an earlier file.
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join(format!("{}.rrd", "a".repeat(251)));
    let json = dir.path().join(format!("{}x.json", "é".repeat(124)));
    assert_eq!((rrd.file_name().unwrap().len(), json.file_name().unwrap().len()), (255, 254));
    for _ in 0..2 {
        let f = run(
            &["-q", "--pixels", "5", "--sigma", "0", "-o", s(&rrd), "--summary", s(&json)],
            Duration::from_secs(60),
        );
        assert!(f.status.success(), "{}", f.stderr);
        assert!(std::fs::metadata(&rrd).unwrap().len() > 0);
        let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        assert_eq!(summary["parameters"]["pixels"], 5);
        no_temporary(dir.path());
    }
}

#[test]
fn an_output_that_is_a_pipe_waits_for_its_reader_then_fails_in_one_line() {
    // Opened without blocking: with no reader, the run ends in one line once --viewer-timeout
    // has passed; with one, the summary goes through the pipe.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for option in ["-o", "--summary"] {
        let mut args = vec!["-q", "--pixels", "5", "--sigma", "0", "--viewer-timeout", "1", option, s(&fifo)];
        if option == "--summary" {
            args.push("--no-file");
        }
        let f = run(&args, Duration::from_secs(20));
        assert!(!f.status.success());
        assert!(one_line(&f).contains("a pipe with no reader for 1 s"), "{}", f.stderr);
    }
    let reader = std::process::Command::new("cat").arg(&fifo).stdout(Stdio::piped()).spawn().unwrap();
    let f = run(&["-q", "--pixels", "5", "--sigma", "0", "--no-file", "--summary", s(&fifo)], Duration::from_secs(20));
    assert!(f.status.success(), "{}", f.stderr);
    let read = reader.wait_with_output().unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&read.stdout).unwrap();
    assert_eq!(summary["parameters"]["pixels"], 5);
}

/// The peak resident size of `rotacc args` (the kernel's `VmHWM`, read until it exits), bytes.
fn peak_resident(args: &[&str]) -> u64 {
    let mut child = rotacc(args).spawn().unwrap();
    let mut peak = 0;
    while child.try_wait().unwrap().is_none() {
        let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap_or_default();
        if let Some(kb) = status.lines().find_map(|l| l.strip_prefix("VmHWM:")) {
            peak = peak.max(kb.trim().trim_end_matches("kB").trim().parse::<u64>().unwrap_or(0) * 1024);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(child.wait().unwrap().success());
    peak
}

#[test]
fn peak_memory_does_not_grow_with_the_number_of_slices() {
    // A slice of 401 x 401 pixels takes some 20 MB as it is computed; 24 of them, each recorded,
    // exported and summarised as it completes, take no more memory than 2 (within 60 MB).
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    let run = |sigma: &str| {
        peak_resident(&[
            "-q",
            "--method",
            "corners",
            "--pixels",
            "401",
            "--sigma",
            sigma,
            "--no-file",
            "--summary",
            s(&summary),
        ])
    };
    let (two, many) = (run("0,1"), run("0:1:23"));
    assert!(many < two + 60_000_000, "peak {} MB for 24 slices against {} MB for 2", many >> 20, two >> 20);
}

#[test]
fn a_run_that_cannot_fit_in_memory_is_refused_before_it_starts() {
    // Three designs of 2001 x 2001 pixels on 261 slices keep some 76 GB for their comparison:
    // refused in one line, exit 2, at once, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("big.json");
    let f = run(
        &[
            "--pixels",
            "2001",
            "--sigma",
            "0:1:260",
            "--robot",
            "agile-eye",
            "--robot",
            "orbita3d",
            "--robot",
            "bai-2009",
            "--no-file",
            "--summary",
            s(&summary),
        ],
        Duration::from_secs(20),
    );
    assert_eq!(f.status.code(), Some(2), "{}", f.stderr);
    assert!(one_line(&f).contains("of memory") && one_line(&f).contains("not started"), "{}", f.stderr);
    assert!(names(dir.path()).is_empty(), "nothing written");
}
