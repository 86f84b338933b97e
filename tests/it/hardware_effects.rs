//! The hardware effects act as modelled, leave the ground truth alone, and the ablation
//! (Table I under each effect of scenarios/hardware_like.toml and all together) runs.
use std::sync::Arc;

use harness::judge::check::SpecFile;
use harness::run::runner::{self, RunOptions};
use harness::setup::experiment::Experiment;
use harness::studies::ablation::{self, Profile};

use crate::support;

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
            harness::plant::mjcf::LOAD_MOUNT_JOINT,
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
    assert!(html.contains(&harness::render::html::escape(first_line)) && html.contains("ablation_chart.svg"));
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

/// A run of PD with only its feedforward (`k_ff = 5`, no feedback): the command depends on
/// the time alone, so runs that differ in one effect get the same commands and their
/// motions can be compared. The reference starts accelerating at 0.79 m/s² (v = 2.55 V,
/// w = D(v) = 1.21 V); the carriage starts at rest at y = 0.
fn open_loop(duration: f64, substeps: usize, effects: &str) -> harness::run::runner::RunOutcome {
    let text = format!(
        "name = \"o\"\nduration = {duration}\nmetric_period = {duration}\n[physics]\nsubsteps = {substeps}\n\
         [trajectory]\nkind = \"sinusoids\"\noffset = 0.1\n\
         terms = [{{ amplitude = 0.08, omega = 3.141592653589793, phase = -1.5707963267948966 }}]\n\
         {effects}\n[[controllers]]\nkind = \"pd\"\nparams = {{ k_p = 0.0, k_d = 0.0, k_ff = 5.0 }}\n"
    );
    runner::run(&[scenario(&text)], &RunOptions::default())
        .unwrap()
        .remove(0)
}

/// A first-order current loop of bandwidth f delivers the force F_lag with
/// τ·F_lag' = F − F_lag, so by time T it has withheld the impulse ∫(F − F_lag) = τ·F_lag(T):
/// the carriage is slower by τ·E·u(T) than with an ideal amplifier, at 1 and 4 physics
/// substeps alike (the motor gets the loop's mean output over each physics step).
#[test]
fn the_amplifier_withholds_tau_times_its_force() {
    let t_end = 0.05;
    for substeps in [1, 4] {
        let bare = open_loop(t_end, substeps, "");
        let amp = open_loop(t_end, substeps, "[effects]\namplifier = { bandwidth_hz = 2000.0 }");
        let (b, a) = (bare.result.trace.last().unwrap(), amp.result.trace.last().unwrap());
        assert_eq!(a.w, b.w, "open loop: the same commands");
        let tau = 1.0 / (std::f64::consts::TAU * 2000.0);
        // The velocity recorded at the last tick is that of its start, t = T − Ts, where
        // the loop's output is (nearly) the command of the tick before.
        let prev = &amp.result.trace[amp.result.trace.len() - 2];
        let want = tau * 1.55 * prev.w;
        let got = b.xdot - a.xdot;
        assert!(
            (got / want - 1.0).abs() < 0.05,
            "substeps {substeps}: slower by {got:e} m/s, τ·E·u = {want:e} m/s"
        );
        println!("amplifier 2 kHz, {substeps} substep(s): Δẋ {got:e} m/s, τ·E·u {want:e} m/s");
    }
}

/// The converter writes D(v) rounded to its 16-bit codes over ±10 V: every command the
/// motor got is a whole number of LSBs, within half an LSB of D(v).
#[test]
fn the_dac_writes_whole_codes() {
    let s = scenario(
        "name = \"q\"\nduration = 0.5\nmetric_period = 0.25\n[effects]\ndac = { bits = 16, range = 10.0 }\n[[controllers]]\nkind = \"c3\"\n",
    );
    let o = &runner::run(std::slice::from_ref(&s), &RunOptions::default()).unwrap()[0];
    let lsb = 20.0 / 65536.0;
    let mut off_grid = 0;
    for tk in &o.result.trace {
        let exact = s.file.dead_zone.apply(tk.v);
        assert!((tk.w - exact).abs() <= 0.5 * lsb + 1e-15, "{} vs {exact}", tk.w);
        if (tk.w / lsb).fract() != 0.0 {
            off_grid += 1;
        }
    }
    assert_eq!(off_grid, 0);
    assert!(o.result.trace.iter().any(|tk| tk.w != 0.0));
}

/// The encoder reads the true position plus its sub-division error, before quantization:
/// with a resolution far below the error, q − x is the error's formula at x.
#[test]
fn the_encoder_reads_its_interpolation_error() {
    let s = scenario(
        "name = \"i\"\nduration = 0.5\nmetric_period = 0.25\n[sensor]\nresolution = 1e-12\n\
         [effects]\ninterpolation = { amplitude = 0.1e-6, pitch = 20e-6, harmonics = [1.0, 0.5] }\n\
         [[controllers]]\nkind = \"c3\"\n",
    );
    let o = &runner::run(std::slice::from_ref(&s), &RunOptions::default()).unwrap()[0];
    let e = |x: f64| {
        let th = std::f64::consts::TAU * x / 20e-6;
        0.1e-6 * (th.sin() + 0.5 * (2.0 * th).sin())
    };
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for tk in &o.result.trace {
        let err = tk.q - tk.x;
        assert!(
            (err - e(tk.x)).abs() < 2e-12,
            "at x = {}: {err:e} vs {:e}",
            tk.x,
            e(tk.x)
        );
        (lo, hi) = (lo.min(err), hi.max(err));
    }
    // The carriage crosses many signal periods: the extremes reach ±1.299·0.1 µm.
    assert!(hi > 0.125e-6 && lo < -0.125e-6, "{lo:e} {hi:e}");
}

/// A force constant that varies along the travel scales the motor's force where the carriage
/// is: with k_f = 1 + 0.05·cos(2π·y/1 m) ≈ 1.05 over the first millimetres, the carriage
/// gains 0.05·E·∫w dt of velocity over the ideal motor.
#[test]
fn the_force_constant_scales_the_motor_force_where_the_carriage_is() {
    let t_end = 0.05;
    let bare = open_loop(t_end, 1, "");
    let k = open_loop(
        t_end,
        1,
        "[effects]\nforce_constant = { amplitude = 0.05, pitch = 1.0, phase = 1.5707963267948966 }",
    );
    let tr = &k.result.trace;
    let impulse: f64 = tr[..tr.len() - 1].iter().map(|tk| tk.w * 2e-4).sum();
    let want = 0.05 * 1.55 * impulse;
    let got = tr.last().unwrap().xdot - bare.result.trace.last().unwrap().xdot;
    assert!(
        (got / want - 1.0).abs() < 0.05,
        "gained {got:e} m/s, 0.05·E·∫w = {want:e} m/s"
    );
}

/// LuGre friction with F_s = 1.3·F_c: a force ramped slowly (0.2 N/s) on a resting carriage
/// breaks it away at the static friction, 1.3 × 4.6 = 5.98 N. Breakaway: the first tick the
/// carriage is 20 µm from where it rested (pre-sliding is F_s/σ₀ = 2.6 µm here), which at
/// this ramp comes about 0.05 N after the force passes the level ((6·M·20 µm/0.2 N/s)^⅓ =
/// 0.23 s). MuJoCo's own frictionloss is a soft constraint: under a force held below F_c it
/// creeps, and at this ramp it has crept 20 µm by 2.7 N, before the Coulomb level.
#[test]
fn a_lugre_carriage_breaks_away_at_its_static_friction() {
    // Each run ends a second after its breakaway (24 s for 4.6 N, 32 s for 5.98 N): the
    // carriage then slides off towards the end of its travel.
    let breakaway = |duration: f64, effects: &str| {
        let text = format!(
            "name = \"b\"\nduration = {duration}\nmetric_period = 1.0\ntrajectory = {{ kind = \"sinusoids\", offset = 0.0 }}\n\
             disturbance = {{ amplitude = 0.5, omega = 0.02 }}\n{effects}\
             [[controllers]]\nkind = \"pd\"\nparams = {{ k_p = 0.0, k_d = 0.0, k_ff = 0.0 }}\n"
        );
        let o = runner::run(&[scenario(&text)], &RunOptions::default())
            .unwrap()
            .remove(0);
        let m = o.experiment.gantry.truth_y.mass;
        let tr = &o.result.trace;
        let tk = tr.iter().find(|tk| tk.x > 20e-6).expect("breaks away");
        let half = tr.iter().find(|tk| m * tk.f_u >= 2.99).unwrap();
        (m * tk.f_u, half.x, m * half.f_u)
    };
    let (mujoco, _, _) = breakaway(25.0, "");
    let (lugre, presliding, force) = breakaway(
        33.0,
        "[effects]\nfriction = { shape = \"lugre\", static_ratio = 1.3, stribeck_velocity = 0.002, presliding = 2e-6 }\n",
    );
    // Below breakaway the bristles yield: in equilibrium σ₀·z = F, and ż = ẋ·(1 − z/z_s)
    // gives x = −z_s·ln(1 − F/F_s), z_s = F_s/σ₀.
    let (f_s, sigma0) = (5.98, 4.6 / 2e-6);
    let want = -(f_s / sigma0) * (1.0 - force / f_s).ln();
    println!(
        "breakaway: MuJoCo {mujoco:.3} N, LuGre {lugre:.3} N (F_s 5.98 N); pre-sliding at {force:.3} N: {presliding:e} m (LuGre {want:e} m)"
    );
    assert!(mujoco < 4.6, "MuJoCo's frictionloss held up to {mujoco} N");
    assert!((lugre / f_s - 1.0).abs() < 0.03, "LuGre breaks away at {lugre} N");
    assert!(
        (presliding / want - 1.0).abs() < 0.05,
        "pre-sliding {presliding:e} m, LuGre {want:e} m"
    );
}
