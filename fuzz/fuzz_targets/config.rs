//! The walk's TOML config on any text: an error or a config, never a panic; a config that
//! parses round-trips through its TOML, and its walk is checked (ranges, the gait's plan)
//! without a panic.
#![no_main]

use hexapod_sim::app::run::RunConfig;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(config) = RunConfig::from_toml(text) else {
        return;
    };
    let back = RunConfig::from_toml(&config.to_toml()).expect("a config's own TOML parses");
    // NaN settings compare unequal to themselves; their TOML must still read back as NaN.
    assert_eq!(back.to_toml(), config.to_toml());
    // A URDF path would read a file: the built-in robot stands in.
    let config = RunConfig {
        urdf: None,
        ..config
    };
    if let (Ok(robot), Ok(walk)) = (config.robot(), config.walk_config()) {
        let _ = hexapod_sim::walk::check(&robot, &walk);
    }
});
