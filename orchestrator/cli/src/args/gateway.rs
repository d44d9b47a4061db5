//! `swarm gateway` arguments.

use super::num::{int_in, seconds};

/// `swarm gateway`: one domain of a run whose world is on another host.
#[derive(Debug, clap::Args)]
pub struct GatewayArgs {
    /// The world's gateway, as a Zenoh endpoint: `tcp/HOST:PORT`, the `--listen` of the
    /// `swarm run` on the world's host.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: String,
    /// The domain this host runs, in [1, 15]: one of that run's `--remote-domains`.
    #[arg(long, value_name = "D", allow_hyphen_values = true, value_parser = int_in(1u32, 15, ""))]
    pub domain: u32,
    /// How long to wait for the run to be offered, in seconds, in (0, 86400].
    #[arg(long, value_name = "SECONDS", default_value_t = 600.0, allow_hyphen_values = true, value_parser = seconds)]
    pub wait: f64,
}
