//! The `smallsize` binary's modules: the built-in match, the network and log plumbing, the
//! command-line tools. `src/main.rs` is only the command line over these modules; tests
//! and benchmarks drive them directly. The team AI itself is the `smallsize-ai` crate;
//! every clock, socket and file of the team lives here.

pub mod clock;
pub mod game;
pub mod gc_team;
pub mod live;
pub mod log;
pub mod net;
pub mod play;
pub mod replay;
pub mod scene;
pub mod sim_server;
pub mod tools;
pub mod topics;
