//! Child processes of the end-to-end tests: started with their stderr read by a thread,
//! killed when a test fails half-way, waited for with a deadline; free loopback ports.
#![allow(dead_code)] // each test uses its own part of it
#![allow(clippy::disallowed_methods)] // bounding waits on child processes needs the clock

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

use serde_json::Value;

/// Children killed on drop (when the test fails half-way).
pub struct Children(pub Vec<(String, Child)>);

impl Drop for Children {
    fn drop(&mut self) {
        for (_, child) in &mut self.0 {
            if matches!(child.try_wait(), Ok(None)) {
                let _ = child.kill();
                let _ = child.wait();
            }
        }
    }
}

impl Children {
    pub fn running(&mut self, i: usize) -> bool {
        matches!(self.0[i].1.try_wait(), Ok(None))
    }
}

/// A child's stderr lines, read by a thread; `ready` fires on the first line.
pub struct Stderr {
    pub ready: mpsc::Receiver<()>,
    pub lines: thread::JoinHandle<Vec<String>>,
}

pub fn spawn(children: &mut Children, name: &str, args: &[String]) -> Stderr {
    let mut child = Command::new(env!("CARGO_BIN_EXE_smallsize"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
    let stderr = child.stderr.take().expect("piped stderr");
    let (tx, ready) = mpsc::channel();
    let lines = thread::spawn(move || {
        let mut lines = Vec::new();
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if lines.is_empty() {
                let _ = tx.send(());
            }
            lines.push(line);
        }
        lines
    });
    children.0.push((name.to_string(), child));
    Stderr { ready, lines }
}

pub fn free_ports(n: usize) -> Vec<u16> {
    // Held together so that they are distinct, then released for the children.
    let sockets: Vec<UdpSocket> =
        (0..n).map(|_| UdpSocket::bind("127.0.0.1:0").expect("an ephemeral port")).collect();
    sockets.iter().map(|s| s.local_addr().unwrap().port()).collect()
}

pub fn wait_exit(child: &mut Child, name: &str, deadline: Instant) -> String {
    loop {
        if let Some(status) = child.try_wait().expect("try_wait") {
            let mut out = String::new();
            if let Some(mut stdout) = child.stdout.take() {
                std::io::Read::read_to_string(&mut stdout, &mut out).expect("stdout");
            }
            assert!(status.success(), "{name} failed with {status}; stdout: {out}");
            return out;
        }
        assert!(Instant::now() < deadline, "{name} did not exit in time");
        thread::sleep(Duration::from_millis(20));
    }
}

/// The last JSON line a child printed on stdout (its summary).
pub fn summary(stdout: &str, name: &str) -> Value {
    let line = stdout.lines().rev().find(|l| l.starts_with('{')).unwrap_or_else(|| {
        panic!("{name} printed no JSON summary; stdout: {stdout}");
    });
    serde_json::from_str(line).unwrap_or_else(|e| panic!("{name}: bad summary {line}: {e}"))
}

/// The count at `path` in `v`.
pub fn u(v: &Value, path: &[&str]) -> u64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_u64().unwrap_or_else(|| panic!("{path:?} is not a count in {v}"))
}

/// Owned copies of `args`.
pub fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}
