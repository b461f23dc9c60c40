//! Nothing lost: the MCAP match log survives a `kill -9`.
//!
//! The writer closes a chunk and hands it to the OS (`write`, no `fsync`) whenever a second
//! of log time has passed since the last one. SIGKILL ends the process but not the kernel:
//! what was written sits in the page cache and reaches the file (only a power loss or an OS
//! crash could lose it, which `fsync` would be for; see RELIABILITY.md). So a killed
//! process leaves every chunk it closed, and loses at most the open one: at most 1 s of log
//! time.
//!
//! Two tests, both read back with the reference Python reader (`tests/recover_mcap.py`,
//! which keeps the complete chunks of a file without a footer):
//! - the real thing: the built-in match is SIGKILLed mid-match; what is recovered must be
//!   exactly the start of the same seed's complete log, message for message, in chunks
//!   each spanning at most 1 s of log time;
//! - the exact bound: a log is written in this process at known log times and abandoned
//!   without a drop (`mem::forget`: its buffers vanish as a killed process's do, what was
//!   written stays); every message older than 1 s before the last one written must be there.
#![allow(clippy::disallowed_methods)] // bounding waits on a child process needs the clock

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::Value;
use smallsize::log::MatchLog;
use smallsize::topics::Topic;

#[path = "support/reliability.rs"]
mod reliability;
use reliability::write_figures;

/// Largest loss the writer promises, ns of log time.
const LOSS_NS: u64 = 1_000_000_000;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smallsize-kill-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The recovery script's JSON for `log`.
fn recover(log: &Path) -> Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/recover_mcap.py");
    let out = Command::new("python3").arg(script).arg(log).output().expect("python3 runs");
    assert!(
        out.status.success(),
        "the Python mcap reader failed (install .ci/requirements.txt): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the script prints JSON")
}

fn match_command(seed: &str, log: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_smallsize"));
    c.args(["--half", "60", "--quiet", "--seed", seed, "--out"]).arg(log);
    c
}

#[test]
fn a_match_killed_with_sigkill_leaves_a_readable_log_missing_at_most_its_last_second() {
    let dir = scratch("match");
    let full = dir.join("full.mcap");
    let killed = dir.join("killed.mcap");

    // The same seed plays the same match: the complete log is the reference.
    let started = Instant::now();
    let run = match_command("11", &full).output().expect("the binary runs");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let full_wall = started.elapsed();
    let reference = recover(&full);
    assert_eq!(reference["stopped"], "end of file", "the complete log reads to its end");
    let all = reference["messages"].as_array().unwrap();

    // Kill once the log holds a few seconds of match (or after 40 % of the full run's
    // wall time, whichever comes first), well before the end.
    let spawned = Instant::now();
    let mut child = match_command("11", &killed).spawn().expect("the binary starts");
    let deadline = Instant::now() + full_wall.mul_f64(0.4).max(Duration::from_millis(200));
    while Instant::now() < deadline
        && std::fs::metadata(&killed).map(|m| m.len()).unwrap_or(0) < 1 << 20
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().expect("SIGKILL"); // std sends SIGKILL on Unix
    let killed_after = spawned.elapsed();
    let status = child.wait().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(status.signal(), Some(9), "the match ended before the kill: {status:?}");

    let got = recover(&killed);
    let messages = got["messages"].as_array().unwrap();
    assert!(!messages.is_empty(), "nothing recovered: {}", got["stopped"]);
    assert!(messages.len() < all.len(), "killed mid-match, yet all messages are there");
    // Exactly the start of the complete log: no message garbled, none missing in between.
    assert_eq!(&all[..messages.len()], &messages[..], "the recovered messages differ");
    // Every kept chunk spans at most 1 s of log time (plus the message that closed it), and
    // chunks follow each other without gaps: so the open chunk a kill loses is < 1 s too.
    let chunks = got["chunks"].as_array().unwrap();
    assert!(chunks.len() >= 2, "a few chunks were closed before the kill");
    let frame_ns = 20_000_000; // the longest gap between two messages (vision, 60 Hz)
    let mut previous_end = None;
    for c in chunks {
        let (start, end) = (c[0].as_u64().unwrap(), c[1].as_u64().unwrap());
        assert!(end - start <= LOSS_NS + frame_ns, "a chunk spans {} ns", end - start);
        if let Some(p) = previous_end {
            assert!(start >= p && start - p <= frame_ns, "a gap between chunks: {p} → {start}");
        }
        previous_end = Some(end);
    }
    let kept_s = got["last_ns"].as_u64().unwrap() as f64 * 1e-9;
    let figures = serde_json::json!({
        "killed_after_wall_s": killed_after.as_secs_f64(),
        "complete_run_wall_s": full_wall.as_secs_f64(),
        "recovered_messages": messages.len(),
        "complete_messages": all.len(),
        "recovered_log_s": kept_s,
        "chunks": chunks.len(),
        "largest_chunk_span_s": chunks.iter()
            .map(|c| (c[1].as_u64().unwrap() - c[0].as_u64().unwrap()) as f64 * 1e-9)
            .fold(0.0, f64::max),
    });
    write_figures("kill_nine_match.json", &figures);
    // RELIABILITY.md states the bounds asserted here.
    reliability::check_row(
        "kill_match",
        &[format!("{} s", LOSS_NS / 1_000_000_000), format!("{} ms", frame_ns / 1_000_000)],
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn an_abandoned_log_keeps_every_message_older_than_one_second() {
    let dir = scratch("forget");
    let mut worst_loss_ns = 0;
    // Abandon at several instants, on and off the chunk boundaries.
    for (i, last_ms) in [1_500u64, 2_999, 3_000, 3_017, 4_250, 7_777].into_iter().enumerate() {
        let path = dir.join(format!("abandoned-{i}.mcap"));
        let mut log = MatchLog::create(&path).unwrap();
        let mut written = Vec::new();
        // 60 Hz frames from t = 0: vision twice (two cameras), referee, commands, estimates.
        let mut t_ns = 0;
        while t_ns <= last_ms * 1_000_000 {
            for (topic, data) in [
                (Topic::Vision, Vec::new()),
                (Topic::Vision, Vec::new()),
                (Topic::Referee, Vec::new()),
                (Topic::CommandsBlue, Vec::new()),
                // An empty protobuf message is a valid `smallsize.EstimatorState`.
                (Topic::Estimates, Vec::new()),
            ] {
                log.write(topic, t_ns, &data).unwrap();
                written.push(t_ns);
            }
            t_ns += 1_000_000_000 / 60;
        }
        let last = *written.last().unwrap();
        // As SIGKILL would: no drop, no finish; the writer's buffers are gone.
        std::mem::forget(log);
        let got = recover(&path);
        let kept = got["messages"].as_array().unwrap().len();
        // Every message up to 1 s before the last one written is in the file.
        let must = written.iter().filter(|&&t| t + LOSS_NS < last).count();
        assert!(
            kept >= must,
            "abandoned at {last} ns: kept {kept} of {} (need {must})",
            written.len()
        );
        let kept_until = got["last_ns"].as_u64().unwrap_or(0);
        worst_loss_ns = worst_loss_ns.max(last - kept_until);
    }
    assert!(worst_loss_ns <= LOSS_NS);
    reliability::check_row(
        "kill_abandoned",
        &[
            format!("{:.3} s", worst_loss_ns as f64 * 1e-9),
            format!("{} s", LOSS_NS / 1_000_000_000),
        ],
    );
    write_figures(
        "kill_nine_abandoned.json",
        &serde_json::json!({"worst_loss_s": worst_loss_ns as f64 * 1e-9}),
    );
    std::fs::remove_dir_all(dir).ok();
}
