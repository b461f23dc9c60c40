//! Feeds a recorded SSL log's camera frames and referee messages to a [`TeamAi`] and prints
//! the orders it gives, one line per AI frame that brought vision.
//!
//! ```sh
//! cargo run -p smallsize-ai --example replay_log -- [LOG] [blue|yellow] [--force-start]
//! ```
//!
//! `LOG` defaults to the real lab recording in the repository (`data/`, one yellow robot,
//! id 5), the team to yellow. `--force-start`
//! plays as if the referee had said FORCE_START (the recording's referee says HALT
//! throughout, and a halted AI orders every robot to stand still).

use std::fs::File;
use std::io::BufReader;

use smallsize_ai::{AiConfig, PlayingField, TeamAi};
use smallsize_protocol::{
    LogMessage, LogReader, RefereeState, field_geometry_from_wire, referee_from_wire,
    vision_frame_from_wire,
};
use smallsize_types::{Division, RefereeCommand, Team};

const DEFAULT_LOG: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../data/robocin-lab-2023-03-01.log.gz");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let team = if args.iter().any(|a| a == "blue") { Team::Blue } else { Team::Yellow };
    let force_start = args.iter().any(|a| a == "--force-start");
    let path = args
        .iter()
        .find(|a| !a.starts_with("--") && *a != "blue" && *a != "yellow")
        .map_or(DEFAULT_LOG, String::as_str);
    let mut reader = LogReader::new(BufReader::new(File::open(path)?))?;

    let mut ai: Option<TeamAi> = None;
    let mut referee: Option<RefereeState> = None;
    let (mut frames, mut orders) = (0u64, 0u64);
    let mut delay = None;
    for message in reader.messages() {
        let message = message?;
        let now = message.timestamp_s();
        match message.message {
            LogMessage::Referee(r) => {
                let mut state = referee_from_wire(&r)?;
                if force_start {
                    state.command = RefereeCommand::ForceStart;
                }
                referee = Some(state);
            }
            LogMessage::Vision(packet) => {
                if ai.is_none()
                    && let Some(g) = &packet.geometry
                {
                    // The lab field's packet may lack defense-area sizes: fall back to the
                    // division whose field is nearest in size.
                    let field = field_geometry_from_wire(g)
                        .ok()
                        .and_then(|g| PlayingField::from_wire(&g).ok())
                        .unwrap_or_else(|| PlayingField::new(Division::B.field()));
                    ai = Some(TeamAi::new(AiConfig::new(team), field)?);
                }
                let (Some(ai), Some(detection)) = (ai.as_mut(), &packet.detection) else {
                    continue;
                };
                let Ok(converted) = vision_frame_from_wire(detection) else { continue };
                let report = ai.tick(now, vec![converted.frame], referee.as_ref());
                frames += 1;
                delay = Some((report.vision_delay, report.measured_delay));
                for o in &report.orders {
                    orders += 1;
                    println!(
                        "t {now:.3} s  robot {} {:?}: v = ({:+.2}, {:+.2}) m/s, ω = {:+.2} rad/s, kick {:?}, dribbler {}",
                        o.id,
                        team,
                        o.velocity.linear.x,
                        o.velocity.linear.y,
                        o.velocity.angular,
                        o.kick,
                        o.dribbler
                    );
                }
            }
            LogMessage::Tracked(_) => {}
        }
    }
    eprintln!("{frames} frames fed to the AI, {orders} orders printed");
    if let Some((used, measured)) = delay {
        // The recording's robots follow another team's commands, not these orders: the
        // command response tells nothing, and the camera clock is not the recorder's.
        let measured = measured.map_or("no evidence".into(), |m| m.to_string());
        eprintln!("vision delay compensated at the end: {used}; measured: {measured}");
    }
    Ok(())
}
