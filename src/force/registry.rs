//! The registry: every element kind, controller and start hook of the
//! domains, one line each. `[elements.NAME]` tables are dispatched on their
//! `type` through [`KINDS`]; a new element kind is its file (see
//! [`crate::force::build::ElementKind`]) plus one line here.

use super::ForceElement;
use super::build::{BuildCx, ElementKind};
use crate::error::Result;
use crate::model::Model;
use crate::world::World;
use std::any::Any;
use std::sync::Arc;

/// Every element kind.
pub const KINDS: &[Kind] = &[
    kind::<crate::force::spring_damper::SpringDamper>(),
    kind::<crate::force::joint_spring::JointSpring>(),
    kind::<crate::force::bushing::Bushing>(),
    kind::<crate::road::point_tyre::PointTyre>(),
    kind::<crate::road::three_axis_tyre::ThreeAxisTyre>(),
    kind::<crate::road::magic_formula::MagicFormulaTyre>(),
    kind::<crate::machines::bearing::Bearing>(),
    kind::<crate::machines::hub_motor::HubMotor>(),
    kind::<crate::road::air_resistance::AirResistance>(),
    kind::<crate::rail::wheel_rail::WheelRail>(),
    kind::<crate::drivetrain::gear_mesh_element::GearMeshElement>(),
    kind::<crate::drivetrain::shaft_coupling::ShaftCoupling>(),
    kind::<crate::machines::traction_drive::TractionDrive>(),
    kind::<crate::rail::running_resistance::RunningResistance>(),
];

/// A controller built from its description section, if the model has one;
/// controllers write inputs once per step before the elements advance.
pub type ControllerBuilder = fn(&Model) -> Result<Option<Box<dyn super::Controller>>>;

/// Every controller.
pub const CONTROLLERS: &[ControllerBuilder] = &[crate::road::driver::build];

/// Start hooks run after the static equilibrium and the initial offsets (a
/// rolling start computed from the model); each is a no-op for models
/// outside its domain.
pub const START_HOOKS: &[fn(&mut World) -> Result<()>] = &[
    crate::rail::vehicle::rolling::apply,
    crate::road::driver::rolling_start,
];

/// A registered element kind (see [`KINDS`]).
pub struct Kind {
    pub type_name: &'static str,
    parse: fn(toml::Value) -> std::result::Result<Arc<dyn DescObj>, String>,
    build: fn(&dyn Any, &mut BuildCx) -> Result<Box<dyn ForceElement>>,
    files: fn(&dyn Any) -> Vec<String>,
}

impl std::fmt::Debug for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Kind({})", self.type_name)
    }
}

const fn kind<K: ElementKind>() -> Kind {
    Kind {
        type_name: K::TYPE,
        parse: parse::<K>,
        build: build::<K>,
        files: files::<K>,
    }
}

fn parse<K: ElementKind>(v: toml::Value) -> std::result::Result<Arc<dyn DescObj>, String> {
    use serde::Deserialize;
    K::Desc::deserialize(v)
        .map(|d| Arc::new(d) as Arc<dyn DescObj>)
        .map_err(|e| e.message().to_string())
}

fn build<K: ElementKind>(d: &dyn Any, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
    K::build(d.downcast_ref().expect("parsed by this kind"), cx)
}

fn files<K: ElementKind>(d: &dyn Any) -> Vec<String> {
    K::files(d.downcast_ref().expect("parsed by this kind"))
}

/// The kind registered under `type_name`.
pub fn find(type_name: &str) -> Option<&'static Kind> {
    KINDS.iter().find(|k| k.type_name == type_name)
}

/// A typed description, type-erased.
pub trait DescObj: Any + std::fmt::Debug + Send + Sync {
    fn as_any(&self) -> &dyn Any;
}

impl<T: Any + std::fmt::Debug + Send + Sync> DescObj for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// An `[elements.NAME]` table: its kind and its typed description.
#[derive(Clone, Debug)]
pub struct ElementDesc {
    kind: &'static Kind,
    group: Option<String>,
    desc: Arc<dyn DescObj>,
}

impl ElementDesc {
    pub fn type_name(&self) -> &'static str {
        self.kind.type_name
    }
    /// Group for `[switches]`.
    pub fn group(&self) -> Option<&str> {
        self.group.as_deref()
    }
    /// Files the element reads (relative to the description).
    pub fn files(&self) -> Vec<String> {
        (self.kind.files)((*self.desc).as_any())
    }
    /// The description, if it is of kind `K`.
    pub fn get<K: ElementKind>(&self) -> Option<&K::Desc> {
        (*self.desc).as_any().downcast_ref()
    }
    /// Builds the element (named by `cx.begin`).
    pub fn build(&self, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        (self.kind.build)((*self.desc).as_any(), cx)
    }
}

impl<'de> serde::Deserialize<'de> for ElementDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let v = toml::Value::deserialize(d)?;
        let toml::Value::Table(mut t) = v else {
            return Err(D::Error::custom("an element is a table with a `type`"));
        };
        let ty = match t.remove("type") {
            Some(toml::Value::String(s)) => s,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "`type` must be a string, not {}",
                    other.type_str()
                )));
            }
            None => return Err(D::Error::missing_field("type")),
        };
        let Some(kind) = find(&ty) else {
            let names: Vec<String> = KINDS.iter().map(|k| format!("`{}`", k.type_name)).collect();
            return Err(D::Error::custom(format!(
                "unknown variant `{ty}`, expected one of {}",
                names.join(", ")
            )));
        };
        // `group` (for `[switches]`) is common to every kind.
        let group = match t.remove("group") {
            None => None,
            Some(toml::Value::String(s)) => Some(s),
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "`group` must be a string, not {}",
                    other.type_str()
                )));
            }
        };
        let desc = (kind.parse)(toml::Value::Table(t)).map_err(D::Error::custom)?;
        Ok(ElementDesc { kind, group, desc })
    }
}
