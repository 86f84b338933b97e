//! Scenario parsing on arbitrary text: it must return Ok or a named error, never panic, and
//! a parsed scenario's controllers must build or fail with an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = std::path::Path::new("fuzz.toml");
    if let Ok(s) = harness::scenario::Scenario::parse(text, path) {
        for i in 0..s.file.controllers.len() {
            let _ = s.controller(i);
        }
        let _ = s.x_controller();
        let _ = s.variant();
        let spec = s.loop_spec();
        let _ = spec.effects.validate();
        let _ = s.truth_for(
            s.file.controllers[0].kind,
            &harness::model::AxisTruth {
                mass: 20.0,
                b: 0.8,
                a: 0.23,
                e: 1.55,
            },
        );
    }
});
