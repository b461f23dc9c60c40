//! Load: `smallsize play` on loopback, fed by a real `smallsize sim-server`, while junk
//! floods its vision and referee ports at [`JUNK_PER_S`] datagrams per second each. It
//! must keep its 60 Hz tick, keep its memory bounded, count the junk as junk, keep seeing
//! the real stream, and listen only where it was told to.
//!
//! The bounds are generous on purpose: CI is a loaded 2-core machine running the debug
//! build. What was measured goes to `target/reliability/load.json` for RELIABILITY.md.
//! `SMALLSIZE_LOAD_SECONDS` lengthens the run (the 30 s figure in RELIABILITY.md was made
//! so, with the release build: `cargo test --release --test load`).
#![allow(clippy::disallowed_methods)] // pacing the junk and bounding waits needs the clock

use std::collections::BTreeSet;
use std::io::Read;
use std::net::{Ipv4Addr, SocketAddrV4, UdpSocket};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use serde_json::Value;

#[path = "support/reliability.rs"]
mod reliability;

/// Junk datagrams per second sent to each of the two ports.
const JUNK_PER_S: u64 = 10_000;
/// Wall seconds `play` runs by default.
const PLAY_S: f64 = 6.0;
/// The AI's tick rate, Hz.
const TICK_HZ: f64 = 60.0;
/// Largest peak resident memory allowed, bytes (6.5 MB was measured in release).
const MAX_RSS: u64 = 64 << 20;
/// Largest growth of resident memory from 2 s in to the end, bytes.
const MAX_RSS_GROWTH: u64 = 8 << 20;
/// Largest relative deviation of the tick rate from the sender's frame rate and 60 Hz.
const TICK_RATE_TOLERANCE: f64 = 0.2;

struct Kill(Vec<Child>);

impl Drop for Kill {
    fn drop(&mut self) {
        for c in &mut self.0 {
            if matches!(c.try_wait(), Ok(None)) {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

fn free_ports(n: usize) -> Vec<u16> {
    let sockets: Vec<UdpSocket> =
        (0..n).map(|_| UdpSocket::bind("127.0.0.1:0").expect("an ephemeral port")).collect();
    sockets.iter().map(|s| s.local_addr().unwrap().port()).collect()
}

/// `VmHWM` and `VmRSS` of `pid`, bytes.
fn memory(pid: u32) -> Option<(u64, u64)> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb = |key: &str| -> Option<u64> {
        let line = status.lines().find(|l| l.starts_with(key))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|k| k * 1024)
    };
    Some((kb("VmHWM:")?, kb("VmRSS:")?))
}

/// One socket of a process: protocol, local address, kernel drop count.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Socket {
    protocol: &'static str,
    local: SocketAddrV4,
    drops: u64,
}

/// The IPv4 and IPv6 sockets `pid` holds, from its file descriptors and the namespace's
/// `/proc/PID/net/{udp,tcp,udp6,tcp6}` tables (IPv6 ones are reported with an
/// unspecified IPv4 address: there should be none).
fn sockets(pid: u32) -> Vec<Socket> {
    let inodes: BTreeSet<String> = std::fs::read_dir(format!("/proc/{pid}/fd"))
        .map(|d| {
            d.filter_map(|e| std::fs::read_link(e.ok()?.path()).ok())
                .filter_map(|l| {
                    let l = l.to_string_lossy().to_string();
                    l.strip_prefix("socket:[")?.strip_suffix(']').map(str::to_string)
                })
                .collect()
        })
        .unwrap_or_default();
    let mut out = Vec::new();
    for protocol in ["udp", "tcp", "udp6", "tcp6"] {
        let table =
            std::fs::read_to_string(format!("/proc/{pid}/net/{protocol}")).unwrap_or_default();
        for line in table.lines().skip(1) {
            let f: Vec<&str> = line.split_whitespace().collect();
            if f.len() < 10 || !inodes.contains(f[9]) {
                continue;
            }
            let (ip, port) = f[1].split_once(':').expect("ADDR:PORT");
            let port = u16::from_str_radix(port, 16).unwrap();
            let ip = if ip.len() == 8 {
                Ipv4Addr::from(u32::from_str_radix(ip, 16).unwrap().swap_bytes())
            } else {
                Ipv4Addr::UNSPECIFIED
            };
            let drops = f.get(12).and_then(|d| d.parse().ok()).unwrap_or(0);
            out.push(Socket { protocol, local: SocketAddrV4::new(ip, port), drops });
        }
    }
    out.sort();
    out
}

fn json_line(stdout: &str, name: &str) -> Value {
    let line = stdout.lines().rev().find(|l| l.starts_with('{')).unwrap_or_else(|| {
        panic!("{name} printed no JSON summary; stdout: {stdout}");
    });
    serde_json::from_str(line).unwrap()
}

fn wait(child: &mut Child, name: &str, deadline: Instant) -> String {
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut out = String::new();
            child.stdout.take().unwrap().read_to_string(&mut out).unwrap();
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                e.read_to_string(&mut err).unwrap();
            }
            assert!(status.success(), "{name} failed: {status}\n{out}\n{err}");
            return out;
        }
        assert!(Instant::now() < deadline, "{name} did not exit in time");
        thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn play_keeps_its_tick_and_memory_under_a_junk_flood_and_listens_only_where_told() {
    let play_s: f64 =
        std::env::var("SMALLSIZE_LOAD_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(PLAY_S);
    let p = free_ports(4);
    let (vision, referee, blue_ctl, yellow_ctl) = (p[0], p[1], p[2], p[3]);
    let addr = |port: u16| SocketAddrV4::new(Ipv4Addr::LOCALHOST, port);
    let mut kill = Kill(Vec::new());
    let started = Instant::now();
    let deadline = started + Duration::from_secs_f64(play_s + 30.0);

    let play = Command::new(env!("CARGO_BIN_EXE_smallsize"))
        .args(["play", "--team", "blue", "--output", "sim", "--status-every", "0"])
        .args(["--vision", &addr(vision).to_string(), "--referee", &addr(referee).to_string()])
        .args(["--command-addr", &addr(blue_ctl).to_string()])
        .args(["--duration", &play_s.to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("play starts");
    let pid = play.id();
    let mut play = play;
    // The instant play starts its AI (its stderr says so when the geometry arrived).
    let playing = {
        let stderr = play.stderr.take().unwrap();
        thread::spawn(move || {
            use std::io::BufRead;
            let mut at = None;
            let mut lines = Vec::new();
            for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
                if at.is_none() && line.contains("playing") {
                    at = Some(Instant::now());
                }
                lines.push(line);
            }
            (at, lines)
        })
    };
    kill.0.push(play);
    // The server outlives the player, so vision never goes stale on its account.
    let server = Command::new(env!("CARGO_BIN_EXE_smallsize"))
        .args(["sim-server", "--seed", "5", "--bind", "127.0.0.1"])
        .args(["--duration", &(play_s + 4.0).to_string()])
        .args(["--vision", &addr(vision).to_string(), "--referee", &addr(referee).to_string()])
        .args(["--blue-port", &blue_ctl.to_string(), "--yellow-port", &yellow_ctl.to_string()])
        .args(["--control-port", &free_ports(1)[0].to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sim-server starts");
    kill.0.push(server);

    // Junk, paced in bursts every 10 ms, until play has ended: never valid protobuf (a
    // first byte 0xFF is field 31 with the undefined wire type 7), random lengths.
    let stop = Arc::new(AtomicBool::new(false));
    let junk = {
        let stop = Arc::clone(&stop);
        let end = started + Duration::from_secs_f64(play_s + 1.0);
        thread::spawn(move || {
            let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(9);
            let mut buf = [0u8; 1400];
            let (mut sent, t0) = (0u64, Instant::now());
            while !stop.load(Ordering::Relaxed) && Instant::now() < end {
                let due = (t0.elapsed().as_secs_f64() * JUNK_PER_S as f64) as u64;
                while sent < due {
                    let len = rng.random_range(1..=buf.len());
                    rng.fill(&mut buf[..len]);
                    buf[0] = 0xFF;
                    for port in [vision, referee] {
                        let _ = socket.send_to(&buf[..len], ("127.0.0.1", port));
                    }
                    sent += 1;
                }
                thread::sleep(Duration::from_millis(10));
            }
            (sent, t0.elapsed().as_secs_f64())
        })
    };

    // Watch play's memory and sockets while it runs.
    let (mut hwm, mut rss_early, mut rss_late, mut socks) = (0, None, 0, Vec::new());
    while matches!(kill.0[0].try_wait(), Ok(None)) && Instant::now() < deadline {
        if let Some((h, r)) = memory(pid) {
            hwm = hwm.max(h);
            let t = started.elapsed().as_secs_f64();
            if t > 2.0 && rss_early.is_none() {
                rss_early = Some(r);
            }
            if t < play_s - 0.3 {
                rss_late = r;
            }
        }
        if started.elapsed().as_secs_f64() > play_s / 2.0 && socks.is_empty() {
            socks = sockets(pid);
        }
        thread::sleep(Duration::from_millis(50));
    }
    let play_out = wait(&mut kill.0[0], "play", deadline);
    stop.store(true, Ordering::Relaxed);
    let (sent, junk_s) = junk.join().unwrap();
    let server_out = wait(&mut kill.0[1], "sim-server", deadline);
    let summary = json_line(&play_out, "play");
    let server = json_line(&server_out, "sim-server");
    let n = |v: &Value, k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k} in {v}"));

    // Tick rate: over the time play ran its AI, from its "playing" line to its end (the
    // spawn-to-start delay is counted as waiting, so this errs high, by milliseconds).
    let (at, play_err) = playing.join().unwrap();
    let at = at.unwrap_or_else(|| panic!("play never started playing: {play_err:?}"));
    let wall = summary["wall_s"].as_f64().unwrap();
    let ai_s = wall - (at - started).as_secs_f64();
    let ticks = n(&summary, "ticks");
    let tick_hz = ticks as f64 / ai_s;
    // The sender's frame rate: 60 Hz of simulated time at the server's real-time factor.
    let server_wall = server["wall_s"].as_f64().unwrap();
    let sender_hz = TICK_HZ * server["simulated_s"].as_f64().unwrap() / server_wall;
    let vision_rate = n(&summary, "vision_packets") as f64 / wall;
    let server_vision_rate = n(&server, "vision_packets") as f64 / server_wall;
    let junk_hz = sent as f64 / junk_s;
    let bad = n(&summary, "bad_vision") + n(&summary, "bad_referee");
    let figures = serde_json::json!({
        "seconds": play_s,
        "profile": if cfg!(debug_assertions) { "debug" } else { "release" },
        "junk_per_s_per_port": junk_hz.round(),
        "junk_counted": bad,
        "junk_sent": 2 * sent,
        "tick_hz": (tick_hz * 10.0).round() / 10.0,
        "sender_hz": (sender_hz * 10.0).round() / 10.0,
        "stale_ticks": n(&summary, "stale_ticks"),
        "reported_tick_hz": summary["tick_hz"],
        "max_tick_gap_ms": summary["max_tick_gap_ms"],
        "receive_cut_short": summary["receive_cut_short"],
        "vision_per_s": vision_rate.round(),
        "server_vision_per_s": server_vision_rate.round(),
        "vm_hwm_bytes": hwm,
        "rss_growth_bytes": rss_late as i64 - rss_early.unwrap_or(rss_late) as i64,
        "sockets": socks.iter().map(|s| format!("{} {} drops {}", s.protocol, s.local, s.drops)).collect::<Vec<_>>(),
    });
    eprintln!("{}", serde_json::to_string_pretty(&figures).unwrap());
    let name = if cfg!(debug_assertions) { "load.json" } else { "load-release.json" };
    reliability::write_figures(name, &figures);
    // RELIABILITY.md states the bounds asserted below.
    reliability::check_row(
        "load",
        &[
            format!("{JUNK_PER_S}/s per port"),
            format!("{} %", (TICK_RATE_TOLERANCE * 100.0).round()),
            format!("{} MiB", MAX_RSS >> 20),
            format!("{} MiB", MAX_RSS_GROWTH >> 20),
        ],
    );

    // The flood happened and was counted as junk (the kernel may drop some of it when the
    // queue is full; none is taken for data).
    assert!(junk_hz > 0.5 * JUNK_PER_S as f64, "the flood reached only {junk_hz:.0}/s");
    assert!(bad > sent / 2 && bad <= 2 * sent, "junk counted {bad} of {} sent", 2 * sent);
    // The tick kept pace: within 20 % of the simulator's frame rate, and of 60 Hz.
    assert!(
        (tick_hz / sender_hz - 1.0).abs() < 0.2,
        "ticks {tick_hz:.1} Hz, sender {sender_hz:.1}"
    );
    assert!((tick_hz / TICK_HZ - 1.0).abs() < 0.2, "ticks at {tick_hz:.1} Hz");
    // play reports its tick rate itself (over its whole run, the wait for geometry
    // included, so lower), and no tick came more than a quarter second after the last.
    let reported = summary["tick_hz"].as_f64().unwrap();
    assert!(reported > 0.0 && reported <= tick_hz * 1.05, "reported {reported:.1} Hz");
    let gap = summary["max_tick_gap_ms"].as_f64().unwrap();
    assert!(gap < 250.0, "a tick came {gap:.0} ms after the last");
    // The real stream got through: vision never went stale for long, and arrived at (nearly)
    // the rate it was sent.
    assert!(n(&summary, "stale_ticks") * 10 < ticks, "stale: {summary}");
    assert!(
        vision_rate > 0.8 * server_vision_rate,
        "vision {vision_rate:.0}/s of {server_vision_rate:.0}/s"
    );
    // Memory stayed bounded and flat.
    assert!(hwm > 0 && hwm < MAX_RSS, "VmHWM {hwm} bytes");
    let early = rss_early.unwrap_or(0);
    assert!(rss_late < early + MAX_RSS_GROWTH, "RSS grew {early} → {rss_late} bytes");
    // Listening only where told: UDP on exactly the vision and referee addresses, plus
    // the command sender's ephemeral port (its replies come back there); no TCP, no IPv6.
    assert!(!socks.is_empty(), "no sockets seen");
    assert!(socks.iter().all(|s| s.protocol == "udp"), "{socks:?}");
    let told: BTreeSet<SocketAddrV4> = [addr(vision), addr(referee)].into();
    let bound: BTreeSet<SocketAddrV4> = socks.iter().map(|s| s.local).collect();
    let others: Vec<&Socket> = socks.iter().filter(|s| !told.contains(&s.local)).collect();
    assert!(told.is_subset(&bound), "not listening where told: {socks:?}");
    assert_eq!(others.len(), 1, "one command socket besides: {socks:?}");
    assert!(others[0].local.port() >= 1024, "the command socket took a fixed port: {socks:?}");
}
