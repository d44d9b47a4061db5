//! `swarm scenario`: which preset's complete file to print.

use swarm_protocol::scenario::ArenaKind;

/// `swarm scenario` arguments.
#[derive(Debug, clap::Args)]
pub struct ScenarioArgs {
    /// The arena preset the file starts from: open (the paper's empty arena) or
    /// constrained (its three corridors); `swarm run --config` reads the file back to
    /// exactly that scenario [default: open].
    #[arg(long, value_enum)]
    pub preset: Option<ArenaKind>,
}
