//! Element kinds as plug-ins and the context they build in.
//!
//! A kind is one file: its type name ([`ElementKind::TYPE`], the `type = "…"`
//! of `[elements.NAME]`), its description struct (serde, `deny_unknown_fields`)
//! and how it builds an element from it through a [`BuildCx`]. One line in
//! [`crate::force::registry`] adds it.
//!
//! The build context resolves link and joint names, hands out road
//! excitation slots, keeps state shared by the elements of one domain (a
//! tabulated track, …) and holds the one set of validators, whose errors all
//! name the file and `elements.NAME`.

use super::ForceElement;
use crate::error::{Error, Result};
use crate::math::*;
use crate::model::urdf::JointKind;
use crate::model::{LinkFrame, Model};
use std::any::{Any, TypeId};
use std::collections::HashMap;

/// One element kind.
pub trait ElementKind: 'static {
    /// The `type` string of its description tables.
    const TYPE: &'static str;
    /// Its description (`#[serde(deny_unknown_fields)]`).
    type Desc: serde::de::DeserializeOwned + Clone + std::fmt::Debug + Send + Sync + 'static;
    /// Builds the element named [`BuildCx::name`].
    fn build(d: &Self::Desc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>>;
    /// Files the description reads, relative to the description file.
    fn files(_d: &Self::Desc) -> Vec<String> {
        Vec::new()
    }
}

/// What an element kind may use while it builds.
pub struct BuildCx<'a> {
    pub model: &'a Model,
    name: String,
    what: String,
    group: Option<String>,
    n_slots: usize,
    shared: HashMap<TypeId, Box<dyn Any>>,
}

impl<'a> BuildCx<'a> {
    pub fn new(model: &'a Model) -> Self {
        BuildCx {
            model,
            name: String::new(),
            what: String::new(),
            group: None,
            n_slots: 0,
            shared: HashMap::new(),
        }
    }

    /// Starts building the element `name` of `[switches]` group `group`.
    pub fn begin(&mut self, name: &str, group: Option<&str>) {
        self.name = name.to_string();
        self.what = format!("elements.{name}");
        self.group = group.map(str::to_string);
    }

    /// The element's `group` (for `[switches]`), common to every kind.
    pub fn group(&self) -> Option<String> {
        self.group.clone()
    }

    /// Name of the element being built.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// `elements.NAME`, the prefix of every message about it.
    pub fn what(&self) -> &str {
        &self.what
    }

    /// An input error about this element: `elements.NAME: msg`.
    pub fn err(&self, msg: impl std::fmt::Display) -> Error {
        Error::input(&self.model.path, format!("{}: {msg}", self.what))
    }

    /// An input error not prefixed by the element (a shared section's key).
    pub fn err_at(&self, msg: impl std::fmt::Display) -> Error {
        Error::input(&self.model.path, msg.to_string())
    }

    /// A link by name (`"world"` is the ground).
    pub fn link(&self, name: &str) -> Result<LinkFrame> {
        self.model.resolve_link(name, &self.what)
    }

    /// A link that must not be the ground (`role`: "wheel", "rim", …).
    pub fn moving_link(&self, name: &str, role: &str) -> Result<LinkFrame> {
        let lf = self.link(name)?;
        if lf.body == 0 {
            return Err(self.err(format!("the {role} cannot be the ground")));
        }
        Ok(lf)
    }

    /// Two links on different rigid bodies.
    pub fn two_links(
        &self,
        (k1, n1): (&str, &str),
        (k2, n2): (&str, &str),
        hint: &str,
    ) -> Result<(LinkFrame, LinkFrame)> {
        let l1 = self.link(n1)?;
        let l2 = self.link(n2)?;
        if l1.body == l2.body {
            return Err(self.err(format!("{k1} and {k2} are on the same rigid body{hint}")));
        }
        Ok((l1, l2))
    }

    /// A model joint by name.
    pub fn joint(&self, name: &str) -> Result<usize> {
        self.model.resolve_joint(name, &self.what)
    }

    /// A revolute joint: (index, unit axis at the URDF pose, parent body, child body).
    pub fn revolute(&self, name: &str) -> Result<(usize, DVec3, usize, usize)> {
        revolute(self.model, name, &self.what)
    }

    /// A point given in a link's frame, in its body's frame.
    pub fn point(&self, lf: LinkFrame, p: [f64; 3]) -> DVec3 {
        self.model.point_in_body(lf, p)
    }

    /// A point given in a link's frame, fixed on the link's body.
    pub(crate) fn body_point(&self, lf: LinkFrame, p: [f64; 3]) -> super::BodyPoint {
        super::BodyPoint {
            body: lf.body,
            p_b: self.point(lf, p),
        }
    }

    /// A new road excitation slot (one per tyre, in element order).
    pub fn road_slot(&mut self) -> usize {
        self.n_slots += 1;
        self.n_slots - 1
    }

    /// Number of road slots handed out.
    pub fn n_slots(&self) -> usize {
        self.n_slots
    }

    /// State shared by the elements of one domain, created on first use.
    pub fn shared<T: Default + 'static>(&mut self) -> &mut T {
        self.shared
            .entry(TypeId::of::<T>())
            .or_insert_with(|| Box::new(T::default()))
            .downcast_mut()
            .expect("keyed by its type")
    }

    /// Index of the `signal` input named `name` (read by the element as `key`).
    pub fn signal_input(&self, key: &str, name: &str) -> Result<usize> {
        signal_input(self.model, &self.what, key, name)
    }

    /// `v`, which must be finite.
    pub fn finite(&self, key: &str, v: f64) -> Result<f64> {
        check(self.model, &self.what, key, v, Bound::Finite)
    }

    /// `v`, which must be finite and ≥ 0.
    pub fn nonneg(&self, key: &str, v: f64) -> Result<f64> {
        check(self.model, &self.what, key, v, Bound::NonNegative)
    }

    /// Checks every `(key, v)` as [`Self::nonneg`] does, in order.
    pub(crate) fn nonneg_each<const N: usize>(&self, kv: [(&str, f64); N]) -> Result<()> {
        for (key, v) in kv {
            self.nonneg(key, v)?;
        }
        Ok(())
    }

    /// `v`, which must be finite and > 0.
    pub fn positive(&self, key: &str, v: f64) -> Result<f64> {
        check(self.model, &self.what, key, v, Bound::Positive)
    }

    /// `v` normalised; it must be finite and non-zero.
    pub fn unit(&self, key: &str, v: [f64; 3]) -> Result<DVec3> {
        let a = DVec3::from_array(v);
        if a.is_finite() && a.length() > 1e-12 {
            Ok(a.normalize())
        } else {
            Err(self.err(format!("{key} must be a non-zero vector")))
        }
    }
}

/// What [`check`] requires of a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Finite,
    NonNegative,
    Positive,
}

/// `v` if it is finite and within `bound`, else `WHAT: KEY = V must be …`.
pub fn check(model: &Model, what: &str, key: &str, v: f64, bound: Bound) -> Result<f64> {
    let (ok, tail) = match bound {
        Bound::Finite => (v.is_finite(), ""),
        Bound::NonNegative => (v.is_finite() && v >= 0.0, " and ≥ 0"),
        Bound::Positive => (v.is_finite() && v > 0.0, " and > 0"),
    };
    if ok {
        Ok(v)
    } else {
        Err(Error::input(
            &model.path,
            format!("{what}: {key} = {v} must be finite{tail}"),
        ))
    }
}

/// Index of the `signal` input named `name`, read as `key` by `what`.
pub fn signal_input(model: &Model, what: &str, key: &str, name: &str) -> Result<usize> {
    let bad = |msg: String| Error::input(&model.path, format!("{what}: {msg}"));
    match model.input_index(name) {
        Some((k, true)) => Ok(k),
        Some((_, false)) => Err(bad(format!(
            "{key} = '{name}' must be an input of type = \"signal\""
        ))),
        None => {
            let names = model.input_names();
            Err(bad(format!(
                "{key} = '{name}': no such entry in [inputs] (add `[inputs.{name}] type = \"signal\"`){}",
                crate::model::overrides::suggest(name, &names, "inputs")
            )))
        }
    }
}

/// A revolute joint's axis (unit, world, URDF pose), parent and child bodies.
pub fn revolute(model: &Model, name: &str, what: &str) -> Result<(usize, DVec3, usize, usize)> {
    let j = model.resolve_joint(name, what)?;
    let mj = &model.joints[j];
    if !matches!(mj.kind, JointKind::Revolute | JointKind::Continuous) {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: joint '{name}' is {}, a revolute or continuous joint is needed",
                mj.kind.name()
            ),
        ));
    }
    let x = model.bodies[mj.parent_body].x_world_body0 * mj.x_parent_joint;
    Ok((j, x.rotation * DVec3::X, mj.parent_body, mj.child_body))
}
