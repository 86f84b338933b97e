//! Scenario loading on arbitrary text: `Experiment::parse` (the file's keys, the loop's
//! settings, the model or its variant, the travel, every controller's plan) must return an
//! experiment or a named error, never panic; an experiment's plans must build.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = std::path::Path::new("fuzz.toml");
    let model = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/gantry.xml");
    let ctx = harness::setup::experiment::Context::new(rust_ctrl::Registry::builtin(), model);
    if let Ok(e) = harness::setup::experiment::Experiment::parse(text.to_string(), path, &ctx, &Default::default()) {
        for c in e.controllers.iter().chain(&e.x_axis) {
            let built = c.build();
            assert_eq!(built.theta_names().len(), c.truth.len());
        }
        let _ = e.warnings();
    }
});
