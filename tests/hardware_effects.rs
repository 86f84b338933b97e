//! The hardware effects act as modelled, leave the ground truth alone, and the ablation
//! (Table I under each effect of scenarios/hardware_like.toml and all together) runs.
use std::sync::Arc;

use harness::ablation::{self, Profile};
use harness::check::SpecFile;
use harness::experiment::Experiment;
use harness::runner::{self, RunOptions};

mod support;

fn scenario(text: &str) -> Arc<Experiment> {
    support::parse(text, &support::repo("scenarios/t.toml")).unwrap()
}

#[test]
fn a_delay_of_one_period_applies_the_previous_output() {
    let s = scenario(
        "name = \"d\"\nduration = 0.5\nmetric_period = 0.25\n[effects]\ndelay = 1\n[[controllers]]\nkind = \"c3\"\n",
    );
    let o = &runner::run(std::slice::from_ref(&s), &RunOptions::default()).unwrap()[0];
    let tr = &o.result.trace;
    assert_eq!(tr[0].w, 0.0);
    for k in 1..tr.len() {
        assert_eq!(tr[k].w, s.file.dead_zone.apply(tr[k - 1].v), "tick {k}");
    }
}

#[test]
fn the_resonant_mount_keeps_the_truth_and_has_its_frequency() {
    let s = scenario(
        "name = \"r\"\n[effects]\nresonance = { frequency_hz = 150.0, damping_ratio = 0.02 }\n[[controllers]]\nkind = \"c3\"\n",
    );
    let g = &s.gantry;
    let th = g.truth_y.theta(&s.file.dead_zone);
    let want = [0.8, 0.23, 1.395, 1.674, 1.55, -1.55];
    for i in 0..6 {
        approx::assert_relative_eq!(th[i], want[i], max_relative = 1e-12);
    }
    let m = &g.model;
    let j = m
        .name_to_id(
            harness::mujoco_rs::prelude::MjtObjBase::mjOBJ_JOINT,
            harness::mjcf::LOAD_MOUNT_JOINT,
        )
        .expect("the mount joint");
    let body = m.jnt_bodyid()[j] as usize;
    let (k, mass) = (m.jnt_stiffness()[j], m.body_mass()[body]);
    let f = (k / mass).sqrt() / std::f64::consts::TAU;
    approx::assert_relative_eq!(f, 150.0, max_relative = 1e-12);
    approx::assert_relative_eq!(
        m.dof_damping()[m.jnt_dofadr()[j] as usize] / (2.0 * (k * mass).sqrt()),
        0.02,
        max_relative = 1e-12
    );
}

#[test]
fn cogging_pushes_a_resting_carriage_as_its_force_says() {
    // Open loop, no friction-free path: hold the Y motor at 0 V with a cogging force larger
    // than the 4.6 N dry friction; the carriage starts to move towards the force's sign.
    let text = "name = \"c\"\nduration = 0.02\nmetric_period = 0.01\ntrajectory = { kind = \"sinusoids\", offset = 0.0 }\n\
                [effects]\ncogging = { amplitude = 20.0, pitch = 0.03, phase = 1.5707963267948966 }\n\
                [[controllers]]\nkind = \"pd\"\nparams = { k_p = 0.0, k_d = 0.0, k_ff = 0.0 }\n";
    let s = scenario(text);
    let o = &runner::run(&[s], &RunOptions::default()).unwrap()[0];
    let last = o.result.trace.last().unwrap();
    // F = 20·sin(π/2) = 20 N at y = 0, net of friction 15.4 N on 20 kg: 0.77 m/s², 0.02 s → 154 µm.
    let want = 0.5 * (20.0 - 4.6) / 20.0 * 0.02f64.powi(2);
    assert!(
        last.x > 0.5 * want && last.x < 1.5 * want,
        "moved {} m, expected about {want} m",
        last.x
    );
}

#[test]
fn the_ablation_runs_every_effect_alone_and_together() {
    let d = support::defaults();
    let dir = d.scenarios.clone();
    let profile = Profile::load(&d.profile).unwrap();
    let (exp1, exp2) = (support::scenario("exp1"), support::scenario("exp2"));
    let ordering = SpecFile::load(&d.spec).unwrap().ordering;
    assert_eq!(
        ordering.len(),
        4,
        "the paper's ordering: C3 ≈ C4, C3 < C2 < C1, C3 < C5"
    );
    let table = ablation::run(
        &support::context(),
        &exp1,
        &exp2,
        &profile,
        &ordering,
        &RunOptions::default(),
    )
    .unwrap();
    assert!(table.warnings.is_empty(), "{:?}", table.warnings);
    let rows = table.rows;
    let text = ablation::text(&rows);
    println!("{text}");
    assert_eq!(rows.len(), profile.rows().len());
    let ideal = &rows[0];
    assert!(ideal.ordering_holds(), "{:?}", ideal.ordering);
    assert!(ideal.rms_um[2].unwrap() < 1.0);
    // Every effect is live: it moves at least one entry of Table I by more than 1 %.
    for r in &rows[1..] {
        let moved = r
            .rms_um
            .iter()
            .zip(&ideal.rms_um)
            .chain(r.max_um.iter().zip(&ideal.max_um))
            .any(|(a, b)| (a.unwrap() / b.unwrap() - 1.0).abs() > 0.01);
        assert!(moved, "row '{}' changes nothing", r.name);
    }
    // The whole profile is harder on C3 than the ideal plant, and the report says how it
    // compares with the paper and whether the ordering survived.
    let all = rows.last().unwrap();
    assert!(all.rms_um[2].unwrap() > ideal.rms_um[2].unwrap());
    assert!(text.contains("within a factor of 2 of the paper's"));
    let out = tempfile::tempdir().unwrap();
    let profile = dir.join("hardware_like.toml");
    let profile_text = std::fs::read_to_string(&profile).unwrap();
    let sources = [(profile.as_path(), profile_text.as_str())];
    let files = ablation::write(out.path(), &rows, &text, &profile, &sources).unwrap();
    assert!(out.path().join("ablation.json").exists());
    // The page shows the profile's text (escaped) with the table and the chart.
    let html = std::fs::read_to_string(out.path().join("ablation.html")).unwrap();
    let first_line = profile_text.lines().next().unwrap();
    assert!(html.contains(&harness::html::escape(first_line)) && html.contains("ablation_chart.svg"));
    for (i, r) in rows.iter().enumerate().filter(|(_, r)| !r.ordering_holds()) {
        assert!(text.contains(&format!("under '{}' the paper's ordering breaks", r.name)));
        // The finding comes with its figures.
        assert!(
            files.contains(&out.path().join(format!("ablation_row{i}_errors.png"))),
            "{files:?}"
        );
    }
}

/// `effects.friction = { shape = "atan" }` moves the Y joint's dry friction out of MuJoCo
/// and applies `−F_c·(2/π)·atan(gain·ẋ)`. A steady push of 2 N, below the 4.6 N breakaway:
/// MuJoCo's frictionloss holds the carriage; the atan law lets it creep at the velocity where
/// the push equals damping and friction, 16·v + 4.6·(2/π)·atan(900·v) = 2 (about 0.9 mm/s).
#[test]
fn an_atan_friction_creeps_where_mujocos_holds() {
    let run = |effects: &str| {
        let text = format!(
            "name = \"f\"\nduration = 0.5\nmetric_period = 0.1\ntrajectory = {{ kind = \"sinusoids\", offset = 0.0 }}\n\
             disturbance = {{ constant = 0.1 }}\n{effects}\
             [[controllers]]\nkind = \"pd\"\nparams = {{ k_p = 0.0, k_d = 0.0, k_ff = 0.0 }}\n"
        );
        let o = &runner::run(&[scenario(&text)], &RunOptions::default()).unwrap()[0];
        (o.result.trace.last().unwrap().xdot, o.experiment.gantry.truth_y.a)
    };
    let (held, truth_held) = run("");
    let (crept, truth_crept) = run("[effects]\nfriction = { shape = \"atan\", gain = 900.0 }\n");
    // The push: M·f_u = 20 kg · 0.1 m/s² = 2 N.
    let (push, damping, f_c) = (2.0, 16.0, 4.6);
    let g = |v: f64| damping * v + f_c * std::f64::consts::FRAC_2_PI * (900.0 * v).atan() - push;
    let (mut lo, mut hi) = (0.0, 0.01);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 { hi = mid } else { lo = mid }
    }
    let want = 0.5 * (lo + hi);
    assert!(
        held.abs() < 1e-5,
        "MuJoCo's frictionloss lets the carriage move at {held} m/s"
    );
    assert!(
        (crept / want - 1.0).abs() < 0.01,
        "creeps at {crept} m/s, the atan law gives {want} m/s"
    );
    // The truth keeps A = F_c/M = 0.23: the Coulomb level is the same, only its shape moved.
    assert!(
        truth_held == truth_crept && (truth_crept - 0.23).abs() < 1e-12,
        "{truth_held} {truth_crept}"
    );
    println!("push 2 N: MuJoCo's friction {held:e} m/s, atan {crept:e} m/s (law {want:e} m/s)");
}
