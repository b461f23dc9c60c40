//! Compiles the SSL `.proto` definitions in `proto/` with the pure-Rust `protox` compiler
//! (no `protoc` download), generates prost messages, and writes the encoded
//! `FileDescriptorSet` to `OUT_DIR/ssl_descriptor_set.bin` for MCAP schemas.

use prost::Message;
use std::path::PathBuf;

const PROTOS: &[&str] = &[
    "ssl_gc_common.proto",
    "ssl_gc_geometry.proto",
    "ssl_vision_detection.proto",
    "ssl_vision_geometry.proto",
    "ssl_vision_wrapper.proto",
    "ssl_vision_detection_tracked.proto",
    "ssl_vision_wrapper_tracked.proto",
    "ssl_gc_game_event.proto",
    "ssl_gc_referee_message.proto",
    "ssl_simulation_error.proto",
    "ssl_simulation_config.proto",
    "ssl_simulation_control.proto",
    "ssl_simulation_robot_control.proto",
    "ssl_simulation_robot_feedback.proto",
    "ssl_simulation_synchronous.proto",
    "grSim_Commands.proto",
    "grSim_Replacement.proto",
    "grSim_Packet.proto",
    "ssl_gc_rcon.proto",
    "ssl_gc_rcon_team.proto",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR")?);
    for file in PROTOS {
        println!("cargo:rerun-if-changed=proto/{file}");
    }
    let descriptors = protox::compile(PROTOS, ["proto"])?;
    std::fs::write(out_dir.join("ssl_descriptor_set.bin"), descriptors.encode_to_vec())?;
    prost_build::Config::new().compile_fds(descriptors)?;
    Ok(())
}
