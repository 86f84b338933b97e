//! The FMU's variables, derived from its scenario alone, so that the exporter (which writes
//! them into `modelDescription.xml`) and the FMU's binary (which reads the same scenario
//! from `resources/`) number them the same way.
//!
//! | value references | causality | what |
//! |---|---|---|
//! | `y.v` (`x.v`) | input | the command of each driven axis (V), held over the step |
//! | `y.q`, `y.qv`, `y.x`, `y.xdot`, `y.w` | output | Y's encoder position and velocity, true position and velocity, the dead-zone's output |
//! | `x.q`, `x.qv`, `x.x`, `x.xdot` | output | the same for X, in a two-axis scenario |
//! | `tool.x`, `tool.y`, `tool.z` | output | the tool point in the world, where the model has the site |
//! | `communication_step` | parameter | the control period of the FMU (default: the scenario's Ts) |
//! | `dead_zone.*`, `sensor.*` | parameter | the simulated dead-zone, the encoder, its noise and seed |
//! | `effects.*`, `disturbance.*`, `mechanisms.*`, `payloads[i].*` | parameter | every number the scenario file sets in these tables |
//!
//! A parameter is a number the scenario file writes (a TOML float: Real; an integer:
//! Integer), set at initialisation only (`variability="fixed"`): the FMU applies it to the
//! scenario as the key path it is named by and loads the scenario again, so every check a
//! scenario gets applies to it, and an error names the key. Arrays (cogging's harmonics,
//! a payload's offset) and strings (a friction's shape) stay as the file has them.
//!
//! The outputs have no direct feedthrough (`dependencies=""`): what the FMU puts out at
//! `t_k` was measured before the input of `t_k` acts, as the paper's dSPACE loop does, so a
//! host's closed loop through it has no algebraic loop.
use std::fmt::Write as _;

use harness::Experiment;

/// What a variable is.
#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    /// The command of the Y (0) or X (1) axis.
    Input(usize),
    /// A signal the plant puts out.
    Output(Signal),
    /// The FMU's control period (s).
    CommunicationStep,
    /// A scenario number by its key path.
    Parameter(String),
}

/// The outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// An axis's encoder position (0: Y, 1: X).
    Q(usize),
    /// Its velocity estimate.
    Qv(usize),
    /// Its true position.
    X(usize),
    /// Its true velocity.
    Xdot(usize),
    /// Y's motor voltage, the dead-zone's output.
    W,
    /// The tool point's coordinate (0: x, 1: y, 2: z).
    Tool(usize),
}

/// A Real or an Integer, with its start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A Real.
    Real(f64),
    /// An Integer.
    Integer(i32),
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name (`y.q`, `dead_zone.m_r`).
    pub name: String,
    /// What it is.
    pub role: Role,
    /// Its start value (a parameter's: the scenario's).
    pub start: Value,
    /// Its unit, where it has one.
    pub unit: Option<&'static str>,
    /// Its description in modelDescription.xml.
    pub description: String,
}

impl Variable {
    /// Whether the host may set it before initialisation.
    pub fn is_parameter(&self) -> bool {
        matches!(self.role, Role::Parameter(_) | Role::CommunicationStep)
    }
}

/// The FMU's variables (value reference = index) and what its scenario fixes.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The variables, by value reference.
    pub vars: Vec<Variable>,
    /// The scenario's control period (s).
    pub ts: f64,
    /// Its physics step (s).
    pub h: f64,
    /// Its duration (s), the FMU's default stop time.
    pub duration: f64,
    /// Whether X is driven too (a two-axis scenario).
    pub drives_x: bool,
}

/// The tables whose numbers are parameters (see the module comment).
const PARAMETER_TABLES: [&str; 6] = [
    "dead_zone",
    "sensor",
    "effects",
    "disturbance",
    "mechanisms",
    "payloads",
];

impl Layout {
    /// The variables of the scenario `table` (the file in `resources/`), loaded as `exp`.
    pub fn of(table: &toml::Table, exp: &Experiment) -> Self {
        let spec = &exp.loop_spec;
        let drives_x = spec.x_axis.is_some();
        let tool = exp.gantry.tool_site.is_some();
        let mut vars = vec![];
        let mut push = |name: &str, role: Role, start: Value, unit: Option<&'static str>, description: &str| {
            vars.push(Variable {
                name: name.into(),
                role,
                start,
                unit,
                description: description.into(),
            })
        };
        let axes: &[(usize, &str)] = if drives_x { &[(0, "y"), (1, "x")] } else { &[(0, "y")] };
        for &(i, a) in axes {
            let dz = if i == 0 {
                ", through the dead-zone"
            } else {
                " (X has no dead-zone)"
            };
            push(
                &format!("{a}.v"),
                Role::Input(i),
                Value::Real(0.0),
                Some("V"),
                &format!("command of the {} axis{dz}, held over the step", a.to_uppercase()),
            );
        }
        for &(i, a) in axes {
            let up = a.to_uppercase();
            push(
                &format!("{a}.q"),
                Role::Output(Signal::Q(i)),
                Value::Real(0.0),
                Some("m"),
                &format!("{up} encoder position"),
            );
            push(
                &format!("{a}.qv"),
                Role::Output(Signal::Qv(i)),
                Value::Real(0.0),
                Some("m/s"),
                &format!("{up} encoder velocity (backward difference over the communication step)"),
            );
            push(
                &format!("{a}.x"),
                Role::Output(Signal::X(i)),
                Value::Real(0.0),
                Some("m"),
                &format!("{up} true position (MuJoCo)"),
            );
            push(
                &format!("{a}.xdot"),
                Role::Output(Signal::Xdot(i)),
                Value::Real(0.0),
                Some("m/s"),
                &format!("{up} true velocity (MuJoCo)"),
            );
            if i == 0 {
                push(
                    "y.w",
                    Role::Output(Signal::W),
                    Value::Real(0.0),
                    Some("V"),
                    "dead-zone output D(v) applied over the last step (0 before the first)",
                );
            }
        }
        if tool {
            for (i, c) in ["x", "y", "z"].iter().enumerate() {
                push(
                    &format!("tool.{c}"),
                    Role::Output(Signal::Tool(i)),
                    Value::Real(0.0),
                    Some("m"),
                    &format!("tool point {c} in the world"),
                );
            }
        }
        push(
            "communication_step",
            Role::CommunicationStep,
            Value::Real(spec.ts),
            Some("s"),
            "the FMU's control period: a whole multiple of the physics step; each doStep is a whole number of them",
        );
        let mut params = parameters(table, spec);
        params.sort_by(|a, b| a.0.cmp(&b.0));
        for (key, start) in params {
            let unit = unit_of(&key);
            push(
                &key,
                Role::Parameter(key.clone()),
                start,
                unit,
                "scenario key (applied at initialisation)",
            );
        }
        Self {
            vars,
            ts: spec.ts,
            h: spec.ts / exp.gantry.substeps as f64,
            duration: exp.file.duration,
            drives_x,
        }
    }

    /// The value reference of the variable named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.vars.iter().position(|v| v.name == name)
    }

    /// `modelDescription.xml` (FMI 2.0, co-simulation) for these variables.
    pub fn model_description(&self, model_name: &str, guid: &str, description: &str) -> String {
        let mut x = String::new();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" generationTool="gantry-suite {}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
            esc(model_name),
            esc(description),
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#
        );
        x.push_str(
            r#"  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="errors: bad settings, a refused call, a divergence with its time"/>
    <Category name="logStatusWarning" description="warnings: what the model does that a run may suffer from"/>
    <Category name="logEvents" description="initialisation, payload changes"/>
  </LogCategories>
"#,
        );
        let _ = writeln!(
            x,
            r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
            self.duration, self.ts
        );
        x.push_str("  <ModelVariables>\n");
        for (vr, v) in self.vars.iter().enumerate() {
            let (causality, variability, initial) = match v.role {
                Role::Input(_) => ("input", "continuous", None),
                Role::Output(_) => ("output", "continuous", Some("calculated")),
                Role::CommunicationStep | Role::Parameter(_) => ("parameter", "fixed", Some("exact")),
            };
            let _ = write!(
                x,
                r#"    <ScalarVariable name="{}" valueReference="{vr}" causality="{causality}" variability="{variability}""#,
                esc(&v.name)
            );
            if let Some(i) = initial {
                let _ = write!(x, r#" initial="{i}""#);
            }
            let _ = write!(x, r#" description="{}">"#, esc(&v.description));
            let start = match (&v.role, v.start) {
                (Role::Output(_), _) => String::new(),
                (_, Value::Real(s)) => format!(r#" start="{}""#, real(s)),
                (_, Value::Integer(s)) => format!(r#" start="{s}""#),
            };
            let unit = v.unit.map(|u| format!(r#" unit="{u}""#)).unwrap_or_default();
            match v.start {
                Value::Real(_) => {
                    let _ = writeln!(x, "<Real{start}{unit}/></ScalarVariable>");
                }
                Value::Integer(_) => {
                    let _ = writeln!(x, "<Integer{start}/></ScalarVariable>");
                }
            }
        }
        x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
        let outputs: Vec<usize> = (0..self.vars.len())
            .filter(|&i| matches!(self.vars[i].role, Role::Output(_)))
            .collect();
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{}" dependencies=""/>"#, i + 1);
        }
        x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1);
        }
        x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
        x
    }
}

/// The FMU's parameters: every leaf of the scenario's [`PARAMETER_TABLES`], and the dead-zone
/// and the encoder even where the file leaves them out (unsorted).
fn parameters(table: &toml::Table, spec: &harness::plant::LoopSpec) -> Vec<(String, Value)> {
    let mut params = vec![];
    for t in PARAMETER_TABLES {
        if let Some(v) = table.get(t) {
            leaves(t, v, &mut params);
        }
    }
    // The dead-zone and the encoder are parameters even where the file leaves them out.
    let dz = spec.dead_zone;
    let defaults = [
        ("dead_zone.m_r", Value::Real(dz.m_r)),
        ("dead_zone.b_r", Value::Real(dz.b_r)),
        ("dead_zone.m_l", Value::Real(dz.m_l)),
        ("dead_zone.b_l", Value::Real(dz.b_l)),
        ("sensor.resolution", Value::Real(spec.resolution)),
        ("sensor.noise_std", Value::Real(spec.noise_std)),
    ];
    for (k, v) in defaults {
        if !params.iter().any(|(n, _)| n == k) {
            params.push((k.to_string(), v));
        }
    }
    if !params.iter().any(|(n, _)| n == "sensor.seed")
        && let Ok(s) = i32::try_from(spec.seed)
    {
        params.push(("sensor.seed".into(), Value::Integer(s)));
    }
    params
}

/// The FMU's model identifier: its binary is `binaries/linux64/gantry.so`.
pub const MODEL_IDENTIFIER: &str = "gantry";

/// The numeric leaves of `v` under the key path `path` (tables and arrays of tables).
fn leaves(path: &str, v: &toml::Value, out: &mut Vec<(String, Value)>) {
    match v {
        toml::Value::Float(f) => out.push((path.into(), Value::Real(*f))),
        toml::Value::Integer(i) => {
            if let Ok(i) = i32::try_from(*i) {
                out.push((path.into(), Value::Integer(i)));
            }
        }
        toml::Value::Table(t) => {
            for (k, v) in t {
                leaves(&format!("{path}.{k}"), v, out);
            }
        }
        toml::Value::Array(a) if a.iter().all(|e| e.is_table()) => {
            for (i, e) in a.iter().enumerate() {
                leaves(&format!("{path}[{i}]"), e, out);
            }
        }
        _ => {}
    }
}

/// A parameter's unit, by its last key, where it is plain.
fn unit_of(key: &str) -> Option<&'static str> {
    let last = key.rsplit('.').next().unwrap_or(key);
    Some(match last {
        "m_r" | "m_l" | "seed" | "order" | "bits" | "fraction" | "damping_ratio" | "static_ratio" | "exponent"
        | "gradient" | "harmonics" | "phase" | "delay" | "velocity_window" => return None,
        "b_r" | "b_l" | "saturation" | "range" => "V",
        "resolution" | "noise_std" | "pitch" | "presliding" | "stribeck_velocity" => {
            if last == "stribeck_velocity" {
                "m/s"
            } else {
                "m"
            }
        }
        "mass" => "kg",
        "bandwidth_hz" | "frequency_hz" | "velocity_cutoff_hz" => "Hz",
        _ => return None,
    })
}

/// A Real as XML writes it: Rust's shortest round-trip form (what the FMU reads back).
fn real(v: f64) -> String {
    format!("{v:?}")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
