//! One numeric attribute of a named MJCF element, set by MuJoCo's model editing (MjSpec):
//! what `fit` identifies beside the scenario's keys, written `model.<element>.<name>.<attribute>`
//! (`model.joint.y.damping`, `model.body.y_carriage.mass`, `model.actuator.y_motor.gear`).
//!
//! | element | attributes | what MuJoCo makes of it |
//! |---------|------------|-------------------------|
//! | `joint` | `damping`, `frictionloss`, `armature`, `stiffness` | the dof's viscous force, dry friction, reflected inertia, spring |
//! | `body` | `mass` | the body's explicit inertial mass (its inertia scaled with it, so its radius of gyration stays) |
//! | `geom` | `mass` | a geom's mass, where the body's inertia comes from its geoms |
//! | `actuator` | `gear` | the transmission's force per unit of control |
//!
//! The truth (θ of (37): M from `dof_M0`, B = damping/M, …) is read from the compiled
//! model afterwards, as for a payload, so a changed mass moves every normalised parameter.
use mujoco_rs::prelude::*;

use crate::error::LoadError;

/// The element kinds an edit can name.
const ELEMENTS: [(&str, &[&str]); 4] = [
    ("joint", &["damping", "frictionloss", "armature", "stiffness"]),
    ("body", &["mass"]),
    ("geom", &["mass"]),
    ("actuator", &["gear"]),
];

/// `model.<element>.<name>.<attribute>` = value.
#[derive(Clone, Debug, PartialEq)]
pub struct AttributeEdit {
    /// `joint`, `body`, `geom` or `actuator`.
    pub element: String,
    /// The element's name in the model.
    pub name: String,
    /// The attribute (see the module comment).
    pub attribute: String,
    /// Its value.
    pub value: f64,
}

/// Why a key does not name an attribute an edit can set.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AttributeKeyError {
    /// Not of the form `model.<element>.<name>.<attribute>`.
    #[error("'{0}' is not model.<element>.<name>.<attribute> (for example model.joint.y.damping)")]
    Shape(String),
    /// An element kind edits do not cover.
    #[error("'{key}': no element kind '{element}' (one of joint, body, geom, actuator)")]
    Element {
        /// The key.
        key: String,
        /// The element given.
        element: String,
    },
    /// An attribute the element kind has no edit for.
    #[error("'{key}': a {element} has no numeric attribute '{attribute}' here (one of {known})")]
    Attribute {
        /// The key.
        key: String,
        /// The element kind.
        element: String,
        /// The attribute given.
        attribute: String,
        /// The attributes it has.
        known: String,
    },
}

impl AttributeEdit {
    /// The edit a key names, with `value`; the key's element kind and attribute checked (the
    /// element itself is looked for when the model is edited).
    pub fn parse(key: &str, value: f64) -> Result<Self, AttributeKeyError> {
        let parts: Vec<&str> = key.split('.').collect();
        let [_, element, name, attribute] = parts[..] else {
            return Err(AttributeKeyError::Shape(key.into()));
        };
        if parts[0] != "model" || name.is_empty() {
            return Err(AttributeKeyError::Shape(key.into()));
        }
        let Some((_, attrs)) = ELEMENTS.iter().find(|(e, _)| *e == element) else {
            return Err(AttributeKeyError::Element {
                key: key.into(),
                element: element.into(),
            });
        };
        if !attrs.contains(&attribute) {
            return Err(AttributeKeyError::Attribute {
                key: key.into(),
                element: element.into(),
                attribute: attribute.into(),
                known: attrs.join(", "),
            });
        }
        Ok(Self {
            element: element.into(),
            name: name.into(),
            attribute: attribute.into(),
            value,
        })
    }

    /// The key it was parsed from.
    pub fn key(&self) -> String {
        format!("model.{}.{}.{}", self.element, self.name, self.attribute)
    }

    /// Sets the attribute in `spec` (or, with `read_only`, leaves it). Returns the value
    /// the spec had before.
    fn apply(&self, spec: &mut MjSpec, write: bool) -> Result<f64, LoadError> {
        let key = self.key();
        let missing = |element: &'static str| LoadError::MissingElement {
            key: key.clone(),
            element,
            name: self.name.clone(),
            purpose: "",
        };
        let v = self.value;
        let old = match (self.element.as_str(), self.attribute.as_str()) {
            ("joint", a) => {
                let j = spec.joint_mut(&self.name).ok_or_else(|| missing("joint"))?;
                let old = match a {
                    "damping" => j.damping_mut()[0],
                    "stiffness" => j.stiffness_mut()[0],
                    "frictionloss" => j.frictionloss(),
                    _ => j.armature(),
                };
                if write {
                    match a {
                        "damping" => j.damping_mut()[0] = v,
                        "stiffness" => j.stiffness_mut()[0] = v,
                        "frictionloss" => j.set_frictionloss(v),
                        _ => j.set_armature(v),
                    }
                }
                old
            }
            ("body", _) => {
                let b = spec.body_mut(&self.name).ok_or_else(|| missing("body"))?;
                let old = b.mass();
                if write {
                    if !b.explicitinertial() && old == 0.0 {
                        return Err(LoadError::Attribute {
                            key,
                            why: "the body's mass comes from its geoms: fit model.geom.<name>.mass instead",
                        });
                    }
                    let s = if old > 0.0 { v / old } else { 1.0 };
                    let inertia = *b.inertia_mut();
                    *b.inertia_mut() = inertia.map(|j| j * s);
                    b.set_mass(v);
                }
                old
            }
            ("geom", _) => {
                let g = spec.geom_mut(&self.name).ok_or_else(|| missing("geom"))?;
                let old = g.mass();
                if write {
                    g.set_mass(v);
                }
                old
            }
            _ => {
                let a = spec.actuator_mut(&self.name).ok_or_else(|| missing("actuator"))?;
                let old = a.gear_mut()[0];
                if write {
                    a.gear_mut()[0] = v;
                }
                old
            }
        };
        Ok(old)
    }
}

/// Applies `edits` to `spec`, in order.
pub(crate) fn apply_all(spec: &mut MjSpec, edits: &[AttributeEdit]) -> Result<(), LoadError> {
    for e in edits {
        e.apply(spec, true)?;
    }
    Ok(())
}

/// The value `edit`'s attribute has in `spec` (its `value` unused): where a fit starts.
pub fn read(spec: &mut MjSpec, edit: &AttributeEdit) -> Result<f64, LoadError> {
    edit.apply(spec, false)
}
