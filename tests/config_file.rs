//! `--config FILE`: the checked-in defaults are accepted, a bad value exits with code 2 and
//! a message naming the key and the value, never a panic.

use std::process::Command;

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("smallsize-test-{}-config", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_bad_value_exits_with_code_2_naming_the_key_for_match_play_and_replay() {
    let bad = temp_file("bad.toml", "[actuator]\nlag_s = -0.5\n");
    let runs: [&[&str]; 3] = [
        &["--half", "1", "--no-log", "--quiet", "--config"],
        &["play", "--team", "blue", "--duration", "1", "--config"],
        &["replay", "no-such.log", "--no-log", "--config"],
    ];
    for args in runs {
        let out =
            Command::new(env!("CARGO_BIN_EXE_smallsize")).args(args).arg(&bad).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("actuator.lag_s") && stderr.contains("-0.5"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn an_unknown_key_and_a_missing_file_exit_with_code_2() {
    let typo = temp_file("typo.toml", "[planner]\nnodes_per_frame = 10\n");
    let missing = std::env::temp_dir().join("smallsize-no-such-config.toml");
    for (path, needle) in
        [(typo, "nodes_per_frame".to_string()), (missing.clone(), missing.display().to_string())]
    {
        let out = Command::new(env!("CARGO_BIN_EXE_smallsize"))
            .args(["--half", "1", "--no-log", "--quiet", "--config"])
            .arg(&path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(&needle), "{stderr}");
    }
}

#[test]
fn the_checked_in_default_file_plays_a_short_match() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/ai/config/default.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_smallsize"))
        .args(["--half", "2", "--no-log", "--quiet", "--vision-delay", "4", "--config", file])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The flag overrides the file's 8 frames.
    assert!(stdout.contains("with 4 frames of vision delay"), "{stdout}");
}
