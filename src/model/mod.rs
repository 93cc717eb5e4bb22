//! The constant model: URDF structure + TOML description, validated, with every
//! name resolved to an index.
//!
//! Body partition ("cost-aware assembly"): URDF `fixed` joints merge links into
//! one rigid body; `revolute`, `continuous`, `prismatic`, `planar` and
//! `spherical` joints become rapier multibody joints (reduced coordinates); a
//! `floating` joint makes its child a separate free body, tied to the rest
//! only by the force elements the description names. Each body's frame sits at
//! its centre of mass with the axes of its head link (the first link of the
//! merged group), so rapier never integrates an offset centre of mass.
//! Body 0 is the fixed ground (`"world"`).

pub mod description;
pub mod extends;
pub mod overrides;
pub mod urdf;
pub mod validate;
pub mod values;

use crate::error::{Error, Result};
use crate::math::*;
use description::{Description, RootMode};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use urdf::{JointKind, Shape, Urdf};

/// How a body is attached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyParent {
    /// Body 0.
    Ground,
    /// Welded to the ground (a fixed multibody root).
    Welded,
    /// A free body (6 DOF), the root of its own tree.
    Free,
    /// Child of a multibody joint (index into [`Model::joints`]).
    Joint(usize),
}

/// A rigid body after merging fixed joints.
#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    pub mass: f64,
    /// Inertia about the centre of mass in body axes [kg m²].
    pub inertia: DMat3,
    /// Body frame (at the COM) in the world at the URDF pose.
    pub x_world_body0: Pose,
    pub parent: BodyParent,
    /// URDF links merged into this body (empty for the ground unless the URDF
    /// has a `world` link).
    pub links: Vec<usize>,
    /// Visuals in the body frame.
    pub visuals: Vec<(Pose, Shape, Option<[f64; 4]>)>,
}

/// Where a URDF link lives: its body and its pose in the body frame.
#[derive(Clone, Copy, Debug)]
pub struct LinkFrame {
    pub body: usize,
    pub x_body_link: Pose,
}

/// A multibody joint.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent_body: usize,
    pub child_body: usize,
    /// Joint frame in the parent body frame; its x axis is the joint axis
    /// (z axis for planar: the plane normal).
    pub x_parent_joint: Pose,
    /// The same frame in the child body frame at zero joint coordinate.
    pub x_child_joint: Pose,
    pub ndofs: usize,
    pub limit: Option<(f64, f64)>,
    pub damping: f64,
    pub urdf_index: usize,
}

/// Provenance carried by every output.
#[derive(Clone, Debug, Default)]
pub struct Provenance {
    pub emvib_version: String,
    /// (path, sha256 hex) of every file the model read.
    pub files: Vec<(String, String)>,
    pub overrides: Vec<String>,
}

impl Provenance {
    /// One-line summary for headers.
    pub fn lines(&self) -> Vec<String> {
        let mut v = vec![format!("emvib {}", self.emvib_version)];
        for (p, h) in &self.files {
            v.push(format!("file {p} sha256 {h}"));
        }
        for o in &self.overrides {
            v.push(format!("set {o}"));
        }
        v
    }

    /// Records a file and its hash.
    pub fn add_file(&mut self, path: &Path) -> Result<()> {
        let bytes =
            std::fs::read(path).map_err(|e| Error::input(path, format!("cannot read: {e}")))?;
        let h = Sha256::digest(&bytes);
        let hex: String = h.iter().map(|b| format!("{b:02x}")).collect();
        self.files.push((path.display().to_string(), hex));
        Ok(())
    }
}

/// The constant model.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub path: PathBuf,
    pub desc: Description,
    pub urdf: Urdf,
    pub bodies: Vec<Body>,
    pub link_frames: Vec<LinkFrame>,
    pub joints: Vec<Joint>,
    pub gravity: DVec3,
    pub provenance: Provenance,
    pub warnings: Vec<String>,
}

/// Reads a description file, applies `--set` overrides and builds the model.
///
/// A file with a top-level `extends = "base.toml"` is the base description
/// with this file merged over it ([`extends`]).
pub fn load(path: &Path, sets: &[String]) -> Result<Model> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, format!("cannot read description: {e}")))?;
    // A description that extends another is merged first (see `extends`).
    let mut bases = Vec::new();
    let mut merged = None;
    if let Ok(t) = toml::from_str::<toml::Table>(&text) {
        validate::no_nan(&t, path, Some(&text))?;
        if extends::extends(&t) {
            let (m, b) = extends::resolve(path, t)?;
            validate::no_nan(&m, path, None)?;
            merged = Some(m);
            bases = b;
        }
    }
    // First read the file as written, so errors carry its line numbers.
    let desc: Description = match &merged {
        None => toml::from_str(&text).map_err(|e| Error::input(path, toml_msg(&e)))?,
        Some(m) => {
            use serde::Deserialize;
            Description::deserialize(toml::Value::Table(m.clone())).map_err(|e| {
                Error::input(
                    path,
                    format!("{} (after merging its extends chain)", e.message()),
                )
            })?
        }
    };
    let overrides: Vec<overrides::Override> = sets
        .iter()
        .map(|s| overrides::parse(s))
        .collect::<Result<_>>()?;
    let desc = if overrides.is_empty() {
        desc
    } else {
        let mut table: toml::Table = match merged {
            Some(m) => m,
            None => toml::from_str(&text).map_err(|e| Error::input(path, toml_msg(&e)))?,
        };
        let existed = overrides::apply(&mut table, &overrides)?;
        use serde::Deserialize;
        Description::deserialize(toml::Value::Table(table)).map_err(|e| {
            let new: Vec<String> = overrides
                .iter()
                .zip(&existed)
                .filter(|(_, ex)| !**ex)
                .map(|(o, _)| o.key())
                .collect();
            let hint = if new.is_empty() {
                String::new()
            } else {
                format!(" (new keys from --set: {})", new.join(", "))
            };
            Error::input("--set", format!("{}{hint}", e.message()))
        })?
    };
    let mut m = build(desc, path)?;
    for b in &bases {
        m.provenance.add_file(b)?;
    }
    m.provenance.overrides = sets.to_vec();
    Ok(m)
}

fn toml_msg(e: &toml::de::Error) -> String {
    // toml's Display already carries "TOML parse error at line L, column C".
    validate::excerpt(e.to_string().trim_end())
}

/// Builds the model from a parsed description located at `path`.
pub fn build(desc: Description, path: &Path) -> Result<Model> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let urdf_path = dir.join(&desc.model.urdf);
    let urdf = urdf::load(&urdf_path).map_err(|e| match e {
        Error::Input { origin, msg } if msg.starts_with("cannot read") => Error::input(
            path,
            format!("[model] urdf = '{}': {origin}: {msg}", desc.model.urdf),
        ),
        other => other,
    })?;
    let provenance = provenance(&desc, path, &urdf_path)?;
    let gravity = DVec3::from_array(desc.model.gravity);
    if !gravity.is_finite() {
        return Err(Error::input(path, "[model] gravity must be finite"));
    }

    // World poses of all links at the URDF pose (joint coordinates zero).
    let n = urdf.links.len();
    let (x_world_link, order) = urdf_link_poses(&urdf);

    // Group links into bodies: follow fixed joints.
    let root_is_world = urdf.links[urdf.root].name == "world";
    if root_is_world && desc.model.root == RootMode::Floating {
        return Err(Error::input(
            path,
            "[model] root = \"floating\" but the URDF root link is 'world': use root = \"fixed\"",
        ));
    }
    let mut body_of = vec![usize::MAX; n];
    let mut bodies: Vec<Body> = vec![Body {
        name: "world".into(),
        mass: 0.0,
        inertia: DMat3::ZERO,
        x_world_body0: Pose::IDENTITY,
        parent: BodyParent::Ground,
        links: vec![],
        visuals: vec![],
    }];
    for &l in &order {
        let pj = urdf.parent_joint[l];
        let (merge_into, parent) = match pj {
            None => {
                if root_is_world {
                    (Some(0), BodyParent::Ground)
                } else {
                    (
                        None,
                        match desc.model.root {
                            RootMode::Fixed => BodyParent::Welded,
                            RootMode::Floating => BodyParent::Free,
                        },
                    )
                }
            }
            Some(j) => {
                let uj = &urdf.joints[j];
                match uj.kind {
                    JointKind::Fixed => (Some(body_of[uj.parent]), BodyParent::Ground),
                    JointKind::Floating => (None, BodyParent::Free),
                    _ => (None, BodyParent::Joint(usize::MAX)),
                }
            }
        };
        let b = match merge_into {
            Some(b) => b,
            None => {
                bodies.push(Body {
                    name: urdf.links[l].name.clone(),
                    mass: 0.0,
                    inertia: DMat3::ZERO,
                    x_world_body0: x_world_link[l],
                    parent,
                    links: vec![],
                    visuals: vec![],
                });
                bodies.len() - 1
            }
        };
        body_of[l] = b;
        bodies[b].links.push(l);
    }

    composite_mass_properties(&mut bodies, &urdf, &x_world_link);
    let mut link_frames = Vec::with_capacity(n);
    for l in 0..n {
        let b = body_of[l];
        let x_body_link = bodies[b].x_world_body0.inverse() * x_world_link[l];
        link_frames.push(LinkFrame {
            body: b,
            x_body_link,
        });
    }
    for l in 0..n {
        let b = body_of[l];
        let x = link_frames[l].x_body_link;
        for v in &urdf.links[l].visuals {
            bodies[b]
                .visuals
                .push((x * v.x_link_visual, v.shape.clone(), v.rgba));
        }
    }

    let joints = multibody_joints(&mut bodies, &urdf, &order, &x_world_link, &body_of);

    // A free or welded body must carry mass; a massless body needs descendants.
    for (b, body) in bodies.iter().enumerate().skip(1) {
        if body.mass <= 0.0 {
            let has_child = joints.iter().any(|j| j.parent_body == b);
            if body.parent == BodyParent::Free || !has_child {
                return Err(Error::input(
                    &urdf.path,
                    format!(
                        "link '{}' has no mass (no <inertial>) and carries no jointed links: give it an <inertial>",
                        body.name
                    ),
                ));
            }
        }
    }

    let mut warnings = urdf.warnings.clone();
    if !root_is_world && desc.model.root == RootMode::Fixed && bodies.len() > 1 {
        // Fine: the root link is welded where the URDF places it.
    }
    if desc.scenario.dt.is_nan() {
        warnings.push("scenario.dt is NaN".into());
    }
    let name = desc.model.name.clone();
    let model = Model {
        name,
        path: path.to_path_buf(),
        desc,
        urdf,
        bodies,
        link_frames,
        joints,
        gravity,
        provenance,
        warnings,
    };
    model.validate_scenario()?;
    validate::model(&model)?;
    Ok(model)
}

/// World poses of all links at the URDF pose (joint coordinates zero) and
/// the links in breadth-first order from the root.
fn urdf_link_poses(urdf: &Urdf) -> (Vec<Pose>, Vec<usize>) {
    let n = urdf.links.len();
    let mut x_world_link = vec![Pose::IDENTITY; n];
    let mut order = vec![urdf.root];
    let mut k = 0;
    while k < order.len() {
        let l = order[k];
        for (ji, j) in urdf.joints.iter().enumerate() {
            if j.parent == l {
                x_world_link[j.child] = x_world_link[l] * j.x_parent_joint;
                order.push(j.child);
                let _ = ji;
            }
        }
        k += 1;
    }
    (x_world_link, order)
}

/// Provenance: hashes of the description, the URDF and every file an element reads.
fn provenance(desc: &Description, path: &Path, urdf_path: &Path) -> Result<Provenance> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut provenance = Provenance {
        emvib_version: env!("CARGO_PKG_VERSION").to_string(),
        ..Default::default()
    };
    provenance.add_file(path)?;
    provenance.add_file(urdf_path)?;
    for (name, e) in &desc.elements {
        for f in e.files() {
            let p = dir.join(&f);
            if provenance
                .files
                .iter()
                .any(|(q, _)| *q == p.display().to_string())
            {
                continue;
            }
            provenance.add_file(&p).map_err(|err| match err {
                Error::Input { msg, .. } => {
                    Error::input(path, format!("elements.{name}: '{f}': {msg}"))
                }
                other => other,
            })?;
        }
    }
    Ok(provenance)
}

/// Composite mass properties; body frame at the COM with head-link axes.
fn composite_mass_properties(bodies: &mut [Body], urdf: &Urdf, x_world_link: &[Pose]) {
    for body in bodies.iter_mut().skip(1) {
        let rot = body.x_world_body0.rotation;
        let mut m = 0.0;
        let mut mc = DVec3::ZERO;
        for &l in &body.links {
            let ul = &urdf.links[l];
            m += ul.mass;
            mc += tp(&x_world_link[l], ul.com) * ul.mass;
        }
        let com_w = if m > 0.0 {
            mc / m
        } else {
            body.x_world_body0.translation
        };
        let x_wb = Pose::from_parts(com_w, rot);
        let r_bw = DMat3::from_quat(rot.inverse());
        let mut i_b = DMat3::ZERO;
        for &l in &body.links {
            let ul = &urdf.links[l];
            if ul.mass <= 0.0 {
                continue;
            }
            let r_bl = DMat3::from_quat(rot.inverse() * x_world_link[l].rotation);
            let i_l_b = r_bl * ul.inertia * r_bl.transpose();
            let d = r_bw * (tp(&x_world_link[l], ul.com) - com_w);
            i_b += parallel_axis(i_l_b, ul.mass, d);
        }
        body.mass = m;
        body.inertia = i_b;
        body.x_world_body0 = x_wb;
    }
}

/// Multibody joints (the URDF's non-fixed, non-floating joints), parents first.
fn multibody_joints(
    bodies: &mut [Body],
    urdf: &Urdf,
    order: &[usize],
    x_world_link: &[Pose],
    body_of: &[usize],
) -> Vec<Joint> {
    let mut joints: Vec<Joint> = Vec::new();
    for &l in order {
        let Some(j) = urdf.parent_joint[l] else {
            continue;
        };
        let uj = &urdf.joints[j];
        if matches!(uj.kind, JointKind::Fixed | JointKind::Floating) {
            continue;
        }
        let align = match uj.kind {
            JointKind::Planar => DQuat::from_rotation_arc(DVec3::Z, uj.axis),
            _ => quat_x_to(uj.axis),
        };
        let x_world_joint =
            x_world_link[uj.parent] * uj.x_parent_joint * Pose::from_rotation(align);
        let pb = body_of[uj.parent];
        let cb = body_of[uj.child];
        let ndofs = match uj.kind {
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
            JointKind::Planar | JointKind::Spherical => 3,
            _ => unreachable!("fixed and floating joints are handled above"),
        };
        bodies[cb].parent = BodyParent::Joint(joints.len());
        joints.push(Joint {
            name: uj.name.clone(),
            kind: uj.kind,
            parent_body: pb,
            child_body: cb,
            x_parent_joint: bodies[pb].x_world_body0.inverse() * x_world_joint,
            x_child_joint: bodies[cb].x_world_body0.inverse() * x_world_joint,
            ndofs,
            limit: uj.limit,
            damping: uj.damping,
            urdf_index: j,
        });
    }

    joints
}

impl Model {
    /// The body of a link by name (`"world"` is the ground even without a URDF link).
    pub fn link(&self, name: &str) -> Option<LinkFrame> {
        match self.urdf.link_index(name) {
            Some(l) => Some(self.link_frames[l]),
            None if name == "world" => Some(LinkFrame {
                body: 0,
                x_body_link: Pose::IDENTITY,
            }),
            None => None,
        }
    }

    /// Resolves a link name or returns an error naming the referring item.
    pub fn resolve_link(&self, name: &str, what: &str) -> Result<LinkFrame> {
        self.link(name).ok_or_else(|| {
            let keys: Vec<String> = self.urdf.links.iter().map(|l| l.name.clone()).collect();
            Error::input(
                &self.path,
                format!(
                    "{what}: link '{name}' is not in {}{}",
                    self.urdf.path.display(),
                    overrides::suggest(name, &keys, "")
                ),
            )
        })
    }

    /// Resolves a multibody joint name.
    pub fn resolve_joint(&self, name: &str, what: &str) -> Result<usize> {
        if let Some(j) = self.joints.iter().position(|j| j.name == name) {
            return Ok(j);
        }
        let keys: Vec<String> = self.joints.iter().map(|j| j.name.clone()).collect();
        let extra = match self.urdf.joint_index(name) {
            Some(k) => format!(
                " ('{name}' is a {} joint, which has no coordinate)",
                self.urdf.joints[k].kind.name()
            ),
            None => overrides::suggest(name, &keys, ""),
        };
        Err(Error::input(
            &self.path,
            format!("{what}: joint '{name}' is not a moving joint of the URDF{extra}"),
        ))
    }

    /// Point given in a link frame → point in its body frame.
    pub fn point_in_body(&self, lf: LinkFrame, p_link: [f64; 3]) -> DVec3 {
        tp(&lf.x_body_link, DVec3::from_array(p_link))
    }

    /// Index of the input `name` and whether it is a `signal` input.
    pub fn input_index(&self, name: &str) -> Option<(usize, bool)> {
        let k = self.desc.inputs.get_index_of(name)?;
        Some((
            k,
            matches!(self.desc.inputs[k], description::InputDesc::Signal {}),
        ))
    }

    /// Names of the `[inputs]`.
    pub fn input_names(&self) -> Vec<String> {
        self.desc.inputs.keys().cloned().collect()
    }

    /// Total mass of all bodies [kg].
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Number of degrees of freedom of the tree (before loop closures).
    pub fn tree_dofs(&self) -> usize {
        let free = self
            .bodies
            .iter()
            .filter(|b| b.parent == BodyParent::Free)
            .count();
        6 * free + self.joints.iter().map(|j| j.ndofs).sum::<usize>()
    }

    fn validate_scenario(&self) -> Result<()> {
        let s = &self.desc.scenario;
        let bad = |k: &str, m: &str| Err(Error::input(&self.path, format!("[scenario] {k}: {m}")));
        if !(s.dt > 0.0 && s.dt.is_finite()) {
            return bad("dt", &format!("must be > 0 (got {})", s.dt));
        }
        if !(s.duration > 0.0 && s.duration.is_finite()) {
            return bad("duration", &format!("must be > 0 (got {})", s.duration));
        }
        if !(s.output_rate_hz > 0.0 && s.output_rate_hz.is_finite()) {
            return bad("output_rate_hz", "must be > 0");
        }
        if s.output_rate_hz > 1.0 / s.dt * (1.0 + 1e-9) {
            return bad(
                "output_rate_hz",
                &format!(
                    "{} Hz is above the step rate 1/dt = {} Hz",
                    s.output_rate_hz,
                    1.0 / s.dt
                ),
            );
        }
        if !(s.display_rate_hz > 0.0 && s.display_rate_hz.is_finite()) {
            return bad("display_rate_hz", "must be > 0");
        }
        if s.substeps == Some(0) {
            return bad("substeps", "must be ≥ 1");
        }
        if s.pgs_iterations == Some(0) {
            return bad("pgs_iterations", "must be ≥ 1");
        }
        Ok(())
    }
}
