//! What the simulation's test files share.

use hexapod_sim::{Articulation, Engine, SimConfig};

/// Every engine, and Rapier's two articulations.
pub fn worlds() -> Vec<SimConfig> {
    vec![
        SimConfig::default(),
        SimConfig {
            articulation: Articulation::LegMultibodies,
            ..SimConfig::default()
        },
        SimConfig {
            engine: Engine::Native,
            ..SimConfig::default()
        },
    ]
}

/// The engine and articulation of `config`, for messages.
pub fn label(config: &SimConfig) -> String {
    format!("{} {}", config.engine.name(), config.articulation.name())
}
