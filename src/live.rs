//! The live view: a Foxglove WebSocket server (the `foxglove` SDK) on a loopback address,
//! serving the match log's channels ([`Topic::ALL`]) with the same schemas and bytes as the
//! MCAP file. Open it in the Foxglove app with "Open connection → Foxglove WebSocket" at
//! `ws://ADDR`.
//!
//! The server runs on the SDK's own tokio runtime; publishing is a non-blocking hand-off to
//! it, and a channel nobody subscribed to costs nothing.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;

use anyhow::{Context as _, Result, bail};
use foxglove::{
    ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer,
    WebSocketServerHandle,
};

use crate::topics::Topic;

/// Address `--live` listens on when given without one.
pub const DEFAULT_LIVE_ADDR: &str = "127.0.0.1:8765";

/// A running live view.
pub struct LiveView {
    server: WebSocketServerHandle,
    channels: BTreeMap<Topic, Arc<RawChannel>>,
    addr: SocketAddr,
    // The channels belong to this context; it lives as long as they do.
    _context: Arc<Context>,
}

impl std::fmt::Debug for LiveView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveView").field("addr", &self.addr).finish_non_exhaustive()
    }
}

impl LiveView {
    /// Starts the server on `addr` (port 0: any free port) and advertises every channel.
    /// Only loopback addresses are accepted: the live view is for the team's own machine.
    pub fn start(addr: SocketAddr) -> Result<Self> {
        if !addr.ip().is_loopback() {
            bail!("--live serves on loopback only (127.0.0.1 or ::1), not {}", addr.ip());
        }
        let context = Context::new();
        let server = WebSocketServer::new()
            .name(concat!("smallsize ", env!("CARGO_PKG_VERSION")))
            .bind(addr.ip().to_string(), addr.port())
            .context(&context)
            .start_blocking()
            .with_context(|| format!("cannot start the live view on {addr}"))?;
        let mut channels = BTreeMap::new();
        for topic in Topic::ALL {
            let (name, data) = topic.schema();
            let channel = ChannelBuilder::new(topic.name())
                .context(&context)
                .message_encoding("protobuf")
                .schema(Schema::new(name, "protobuf", data))
                .build_raw()
                .with_context(|| format!("cannot add the live channel {}", topic.name()))?;
            channels.insert(topic, channel);
        }
        let addr = SocketAddr::new(addr.ip(), server.port());
        Ok(Self { server, channels, addr, _context: context })
    }

    /// The address the server listens on (with the real port when 0 was asked for).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.server.client_count()
    }

    /// Sends `data` on `topic` to every subscribed client, stamped `log_time_ns` (ns).
    pub fn publish(&self, topic: Topic, log_time_ns: u64, data: &[u8]) {
        if let Some(channel) = self.channels.get(&topic)
            && channel.has_sinks()
        {
            channel.log_with_meta(data, PartialMetadata { log_time: Some(log_time_ns) });
        }
    }

    /// Stops the server; connected clients are disconnected.
    pub fn stop(self) {
        for channel in self.channels.values() {
            channel.close();
        }
        self.server.stop().wait_blocking();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_addresses_are_served() {
        let err = LiveView::start("0.0.0.0:0".parse().unwrap()).unwrap_err();
        assert!(err.to_string().contains("loopback"), "{err}");
        let live = LiveView::start("127.0.0.1:0".parse().unwrap()).expect("a free loopback port");
        assert!(live.addr().ip().is_loopback() && live.addr().port() != 0);
        assert_eq!(live.clients(), 0);
        // Nobody subscribed: publishing is a no-op, not an error.
        live.publish(Topic::Scene, 0, &[1, 2, 3]);
        live.stop();
    }
}
