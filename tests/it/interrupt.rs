//! SIGINT and SIGTERM during `teq check` exit 130, as every command does (issue 15; it exited
//! 2 with "line 1: interrupted").
//!
//! Not timed: the case file is a FIFO, so the test's open of it for writing returns only once
//! teq has opened it for reading, which it does after installing its signal handler. The test
//! then writes cases that take minutes (RK4 on a dense 50-mass chain),
//! closes the FIFO and sends the signal at once: it arrives while teq reads, parses or measures,
//! long before the work could end (each case, simulated stability, takes 20 s).

use std::io::Write;
use std::os::unix::ffi::OsStrExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn interrupted_by(signal: libc::c_int) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("cases.toml");
    let c = std::ffi::CString::new(fifo.as_os_str().as_bytes()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
    let mut child = Command::new(assert_cmd::cargo::cargo_bin("teq"))
        .arg("check")
        .arg(&fifo)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Blocks until teq opens the FIFO to read it, after its handler is installed.
    let mut w = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
    let k = super::fixed_chain(50);
    for i in 1..=4 {
        writeln!(
            w,
            "[[case]]\nname = \"rk4 on a 50-mass chain, {i}\"\nmethod = \"rk4\"\nequation = \"system\"\n\
             stiffness = \"{k}\"\ncheck = \"simulated-stability\"\nexpect = 2.83\n"
        )
        .unwrap();
    }
    drop(w);
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
    // A generous bound, only so that a regression fails instead of hanging.
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(300) {
            child.kill().unwrap();
            panic!("teq check did not stop on signal {signal}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    (status.code(), err)
}

#[test]
fn sigint_and_sigterm_during_check_exit_130() {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        let (code, err) = interrupted_by(signal);
        assert_eq!(code, Some(130), "signal {signal}: {err}");
        assert!(err.contains("interrupted"), "signal {signal}: {err}");
        assert!(!err.contains("line 1"), "signal {signal}: {err}");
        assert!(!err.contains("panicked"), "signal {signal}: {err}");
    }
}
