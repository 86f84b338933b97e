//! Model loading on arbitrary MJCF text: MuJoCo's parser and compiler, then the suite's
//! name resolution and ground truth. Ok or a named error, never a panic or a crash.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let label = std::path::Path::new("fuzz.xml");
    if let Ok(g) = harness::plant::model::Gantry::from_xml_str(text, label, 2e-4, harness::plant::model::Substeps::FromModel) {
        let _ = g.truth_y.theta(&rust_ctrl::DeadZone::EXP1);
    }
});
