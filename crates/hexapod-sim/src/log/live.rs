//! `walk --live` (the `live` feature): the log's topics served over Foxglove's WebSocket
//! protocol on 127.0.0.1 while the walk runs, the same messages (the same encoded bytes) as
//! the file gets, so that Foxglove ("Open connection", `ws://127.0.0.1:PORT`) shows the walk
//! with the same layout as it happens.

use std::sync::Arc;

use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};

use super::LogError;

/// How often `/robot_description` is sent again (ns of log time), for the clients that
/// connect after it was first sent.
const DESCRIPTION_EVERY: u64 = 1_000_000_000;

/// A WebSocket server publishing the log's channels.
pub struct LiveView {
    /// The channels' context: dropped, it would disconnect them from the server.
    _context: Arc<Context>,
    /// The server, stopped when the view is dropped (`None` after that).
    server: Option<foxglove::WebSocketServerHandle>,
    /// The served channel of each of the log's channels, by its MCAP channel id.
    channels: Vec<Option<Arc<RawChannel>>>,
    /// The MCAP channel id of `/robot_description`, its last message and when it was sent.
    description: (u16, Vec<u8>, Option<u64>),
}

impl std::fmt::Debug for LiveView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveView")
            .field("port", &self.server.as_ref().map(|s| s.port()))
            .finish_non_exhaustive()
    }
}

impl LiveView {
    /// Starts a server on 127.0.0.1:`port` (0 for any free port) with `channels`, each
    /// (MCAP channel id, topic, schema, message encoding); `description` is the channel id of
    /// `/robot_description`.
    pub(super) fn serve(
        port: u16,
        channels: &[(u16, &'static str, Schema, String)],
        description: u16,
    ) -> Result<LiveView, LogError> {
        let context = Context::new();
        let error = |e: foxglove::FoxgloveError| LogError::Live(e.to_string());
        let mut served = vec![None; channels.iter().map(|c| c.0 as usize + 1).max().unwrap_or(0)];
        for (id, topic, schema, encoding) in channels {
            let channel = ChannelBuilder::new(*topic)
                .context(&context)
                .message_encoding(encoding.as_str())
                .schema(schema.clone())
                .build_raw()
                .map_err(error)?;
            served[*id as usize] = Some(channel);
        }
        let server = WebSocketServer::new()
            .name("hexapod walk")
            .bind("127.0.0.1", port)
            .context(&context)
            .start_blocking()
            .map_err(error)?;
        Ok(LiveView {
            _context: context,
            server: Some(server),
            channels: served,
            description: (description, Vec::new(), None),
        })
    }

    /// The server's address, `ws://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        let port = self.server.as_ref().map_or(0, |s| s.port());
        format!("ws://127.0.0.1:{port}")
    }

    /// Publishes `data`, a message of the log's channel `channel_id` at `log_time` ns.
    pub(super) fn publish(&mut self, channel_id: u16, log_time: u64, data: &[u8]) {
        let meta = || PartialMetadata::with_log_time(log_time);
        if channel_id == self.description.0 {
            self.description.1 = data.to_vec();
            self.description.2 = Some(log_time);
        } else if self
            .description
            .2
            .is_some_and(|sent| log_time >= sent + DESCRIPTION_EVERY)
        {
            self.description.2 = Some(log_time);
            if let Some(Some(channel)) = self.channels.get(self.description.0 as usize) {
                channel.log_with_meta(&self.description.1, meta());
            }
        }
        if let Some(Some(channel)) = self.channels.get(channel_id as usize) {
            channel.log_with_meta(data, meta());
        }
    }
}

impl Drop for LiveView {
    /// Stops the server (a server whose handle is dropped would run on) and disconnects its
    /// clients.
    fn drop(&mut self) {
        if let Some(server) = self.server.take() {
            drop(server.stop());
        }
    }
}
