//! URDF loading on `urdf-rs`, converted to emvib's link/joint tables.
//!
//! Conventions (ROS URDF): a joint's `<origin>` places the joint frame in the
//! parent link frame; the child link frame coincides with the joint frame at
//! zero joint coordinate; `<axis>` is given in the joint frame. `rpy` is
//! fixed-axis roll–pitch–yaw. An `<inertial>` gives the centre of mass and the
//! inertia-frame rotation in the link frame; the tensor is about the centre of
//! mass in the inertial frame.
//!
//! A link without `<inertial>` is a massless connector (allowed inside a joint
//! chain, e.g. the light links of a 1-DOF chain); an explicit mass ≤ 0 is an
//! error. Meshes are skipped with a warning (the 3D view shows boxes, cylinders
//! and spheres). Custom XML tags are ignored by `urdf-rs`: emvib's extra data
//! lives in the TOML description.

use crate::error::{Error, Result};
use crate::math::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Visual shape (for the 3D view only).
#[derive(Clone, Debug)]
pub enum Shape {
    Box { size: [f64; 3] },
    Cylinder { radius: f64, length: f64 },
    Sphere { radius: f64 },
    Capsule { radius: f64, length: f64 },
}

/// One visual of a link.
#[derive(Clone, Debug)]
pub struct Visual {
    /// Pose of the visual in the link frame.
    pub x_link_visual: Pose,
    pub shape: Shape,
    pub rgba: Option<[f64; 4]>,
}

/// A URDF link.
#[derive(Clone, Debug)]
pub struct UrdfLink {
    pub name: String,
    /// Mass [kg] (0 for a massless connector).
    pub mass: f64,
    /// Centre of mass in the link frame [m].
    pub com: DVec3,
    /// Inertia about the centre of mass, in link-frame axes [kg m²].
    pub inertia: DMat3,
    pub massless: bool,
    pub visuals: Vec<Visual>,
    /// 1-based line of the `<link>` element.
    pub line: usize,
}

/// URDF joint type (the ones emvib supports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    Revolute,
    Continuous,
    Prismatic,
    /// Six free DOF: becomes a separate free body tied by force elements.
    Floating,
    /// Two translations in the plane normal to `axis` plus rotation about it.
    Planar,
    /// Three rotations about the joint origin.
    Spherical,
}

impl JointKind {
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Floating => "floating",
            JointKind::Planar => "planar",
            JointKind::Spherical => "spherical",
        }
    }
}

/// A URDF joint.
#[derive(Clone, Debug)]
pub struct UrdfJoint {
    pub name: String,
    pub kind: JointKind,
    pub parent: usize,
    pub child: usize,
    /// Joint frame in the parent link frame.
    pub x_parent_joint: Pose,
    /// Unit axis in the joint frame.
    pub axis: DVec3,
    /// Position limits (lower, upper) for revolute and prismatic joints.
    pub limit: Option<(f64, f64)>,
    /// `<dynamics damping>` [N s/m or N m s/rad].
    pub damping: f64,
    pub line: usize,
}

/// A parsed and validated URDF.
#[derive(Clone, Debug)]
pub struct Urdf {
    pub name: String,
    pub path: PathBuf,
    pub links: Vec<UrdfLink>,
    pub joints: Vec<UrdfJoint>,
    /// Index of the root link (the one link without a parent).
    pub root: usize,
    /// Index of the joint whose child is each link (`None` for the root).
    pub parent_joint: Vec<Option<usize>>,
    pub warnings: Vec<String>,
}

impl Urdf {
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

/// Reads and validates a URDF file.
pub fn load(path: &Path) -> Result<Urdf> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, format!("cannot read URDF file: {e}")))?;
    parse(&text, path)
}

/// Parses and validates URDF text; `path` names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<Urdf> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| Error::input(path, format!("malformed URDF: {e}")))?;
    let link_lines = element_lines(text, "link");
    let joint_lines = element_lines(text, "joint");
    let inertial_present = links_with_inertial(text);
    let mut warnings = Vec::new();

    // Links.
    let mut links = Vec::with_capacity(robot.links.len());
    let mut seen = HashMap::new();
    for l in &robot.links {
        let where_ = located("link", &l.name, &link_lines);
        if seen.insert(l.name.clone(), ()).is_some() {
            return Err(Error::input(path, format!("{where_}: duplicate link name")));
        }
        let massless = !inertial_present.contains_key(&l.name);
        let line = link_lines.get(&l.name).copied().unwrap_or(0);
        links.push(convert_link(
            l,
            path,
            &where_,
            massless,
            line,
            &mut warnings,
        )?);
    }
    if links.is_empty() {
        return Err(Error::input(path, "the URDF has no <link>"));
    }
    let index: HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(k, l)| (l.name.as_str(), k))
        .collect();

    // Joints.
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    for j in &robot.joints {
        let where_ = located("joint", &j.name, &joint_lines);
        if joints.iter().any(|o: &UrdfJoint| o.name == j.name) {
            return Err(Error::input(
                path,
                format!("{where_}: duplicate joint name"),
            ));
        }
        let line = joint_lines.get(&j.name).copied().unwrap_or(0);
        let joint = convert_joint(j, path, &where_, &index, line)?;
        let child = joint.child;
        if let Some(prev) = parent_joint[child] {
            return Err(Error::input(
                path,
                format!(
                    "{where_}: link '{}' has two parents (also child of joint '{}'); close loops in the description's [loops] instead",
                    links[child].name,
                    joints_name(&joints, prev)
                ),
            ));
        }
        parent_joint[child] = Some(joints.len());
        joints.push(joint);
    }

    let root = single_root(path, &links, &joints, &parent_joint)?;
    Ok(Urdf {
        name: robot.name.clone(),
        path: path.to_path_buf(),
        links,
        joints,
        root,
        parent_joint,
        warnings,
    })
}

/// `line N: kind 'name'` where the element's line is known, else `kind 'name'`.
fn located(kind: &str, name: &str, lines: &HashMap<String, usize>) -> String {
    match lines.get(name) {
        Some(l) => format!("line {l}: {kind} '{name}'"),
        None => format!("{kind} '{name}'"),
    }
}

/// Converts and checks one `<link>` (`massless`: it has no `<inertial>`).
fn convert_link(
    l: &urdf_rs::Link,
    path: &Path,
    where_: &str,
    massless: bool,
    line: usize,
    warnings: &mut Vec<String>,
) -> Result<UrdfLink> {
    let i = &l.inertial.inertia;
    let x_link_inertial = pose_from_xyz_rpy(l.inertial.origin.xyz.0, l.inertial.origin.rpy.0);
    let r = DMat3::from_quat(x_link_inertial.rotation);
    let i_inertial = inertia_matrix(i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz);
    let inertia = r * i_inertial * r.transpose();
    let mass = l.inertial.mass.value;
    if !massless {
        check_inertia(path, where_, mass, i_inertial)?;
    }
    let visuals = link_visuals(l, path, where_, warnings);
    Ok(UrdfLink {
        name: l.name.clone(),
        mass: if massless { 0.0 } else { mass },
        com: DVec3::from_array(l.inertial.origin.xyz.0),
        inertia: if massless { DMat3::ZERO } else { inertia },
        massless,
        visuals,
        line,
    })
}

/// The shown visuals of a link; a mesh is skipped with a warning.
fn link_visuals(
    l: &urdf_rs::Link,
    path: &Path,
    where_: &str,
    warnings: &mut Vec<String>,
) -> Vec<Visual> {
    let mut visuals = Vec::new();
    for v in &l.visual {
        let x = pose_from_xyz_rpy(v.origin.xyz.0, v.origin.rpy.0);
        let rgba = v
            .material
            .as_ref()
            .and_then(|m| m.color.as_ref())
            .map(|c| c.rgba.0);
        let shape = match &v.geometry {
            urdf_rs::Geometry::Box { size } => Shape::Box { size: size.0 },
            urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                radius: *radius,
                length: *length,
            },
            urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
            urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                radius: *radius,
                length: *length,
            },
            urdf_rs::Geometry::Mesh { filename, .. } => {
                warnings.push(format!(
                    "{}: {where_}: mesh '{filename}' is not shown in the 3D view (use box, cylinder or sphere visuals)",
                    path.display()
                ));
                continue;
            }
        };
        visuals.push(Visual {
            x_link_visual: x,
            shape,
            rgba,
        });
    }
    visuals
}

/// Converts and checks one `<joint>` against the link `index` (not the
/// two-parents check, which needs the joints before it).
fn convert_joint(
    j: &urdf_rs::Joint,
    path: &Path,
    where_: &str,
    index: &HashMap<&str, usize>,
    line: usize,
) -> Result<UrdfJoint> {
    let parent = *index.get(j.parent.link.as_str()).ok_or_else(|| {
        Error::input(
            path,
            format!("{where_}: parent link '{}' does not exist", j.parent.link),
        )
    })?;
    let child = *index.get(j.child.link.as_str()).ok_or_else(|| {
        Error::input(
            path,
            format!("{where_}: child link '{}' does not exist", j.child.link),
        )
    })?;
    if parent == child {
        return Err(Error::input(
            path,
            format!("{where_}: a link cannot be its own parent"),
        ));
    }
    let kind = match j.joint_type {
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Floating => JointKind::Floating,
        urdf_rs::JointType::Planar => JointKind::Planar,
        urdf_rs::JointType::Spherical => JointKind::Spherical,
    };
    let a = DVec3::from_array(j.axis.xyz.0);
    let needs_axis = matches!(
        kind,
        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic | JointKind::Planar
    );
    if needs_axis && !(a.length() > 1e-9 && a.is_finite()) {
        return Err(Error::input(
            path,
            format!("{where_}: <axis xyz> must be a non-zero vector"),
        ));
    }
    let axis = if a.length() > 1e-9 {
        a.normalize()
    } else {
        DVec3::X
    };
    let limit = match kind {
        JointKind::Revolute | JointKind::Prismatic => {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            if lo.is_finite() && hi.is_finite() && lo < hi {
                Some((lo, hi))
            } else {
                None
            }
        }
        _ => None,
    };
    let damping = j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0);
    if !(damping >= 0.0 && damping.is_finite()) {
        return Err(Error::input(
            path,
            format!("{where_}: <dynamics damping> must be ≥ 0"),
        ));
    }
    Ok(UrdfJoint {
        name: j.name.clone(),
        kind,
        parent,
        child,
        x_parent_joint: pose_from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0),
        axis,
        limit,
        damping,
        line,
    })
}

/// Checks that the joints form one tree (exactly one root, no cycle) and returns its root link.
fn single_root(
    path: &Path,
    links: &[UrdfLink],
    joints: &[UrdfJoint],
    parent_joint: &[Option<usize>],
) -> Result<usize> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|&k| parent_joint[k].is_none())
        .collect();
    if roots.is_empty() {
        return Err(Error::input(
            path,
            "the joints form a cycle: no link is without a parent",
        ));
    }
    if roots.len() > 1 {
        let names: Vec<&str> = roots.iter().map(|&k| links[k].name.as_str()).collect();
        return Err(Error::input(
            path,
            format!(
                "more than one root link ({}): connect them with joints",
                names.join(", ")
            ),
        ));
    }
    for k in 0..links.len() {
        let mut cur = k;
        let mut steps = 0;
        while let Some(j) = parent_joint[cur] {
            cur = joints[j].parent;
            steps += 1;
            if steps > links.len() {
                return Err(Error::input(
                    path,
                    format!("the joints form a cycle through link '{}'", links[k].name),
                ));
            }
        }
    }
    Ok(roots[0])
}

fn joints_name(joints: &[UrdfJoint], k: usize) -> &str {
    &joints[k].name
}

/// Mass > 0, inertia positive definite, principal moments obey the triangle
/// inequality (I₁ + I₂ ≥ I₃), with a relative tolerance of 1e-9.
fn check_inertia(path: &Path, where_: &str, mass: f64, i: DMat3) -> Result<()> {
    if !(mass > 0.0 && mass.is_finite()) {
        return Err(Error::input(
            path,
            format!(
                "{where_}: <mass value=\"{mass}\"> must be > 0 (omit <inertial> for a massless connector link)"
            ),
        ));
    }
    if !i.to_cols_array().iter().all(|v| v.is_finite()) {
        return Err(Error::input(
            path,
            format!("{where_}: <inertia> has a non-finite entry"),
        ));
    }
    let e = sym3_eigenvalues(i);
    let scale = e[2].abs().max(1e-300);
    if e[0] <= 1e-12 * scale {
        return Err(Error::input(
            path,
            format!(
                "{where_}: <inertia> is not positive definite (principal moments {:.4e}, {:.4e}, {:.4e} kg m²)",
                e[0], e[1], e[2]
            ),
        ));
    }
    if e[0] + e[1] < e[2] * (1.0 - 1e-9) {
        return Err(Error::input(
            path,
            format!(
                "{where_}: <inertia> violates the triangle inequality I1 + I2 >= I3 (principal moments {:.4e}, {:.4e}, {:.4e} kg m²): no rigid body has this inertia",
                e[0], e[1], e[2]
            ),
        ));
    }
    Ok(())
}

/// 1-based line numbers of `<tag ... name="X"` elements.
fn element_lines(text: &str, tag: &str) -> HashMap<String, usize> {
    let mut out = HashMap::new();
    let open = format!("<{tag}");
    let mut pos = 0;
    while let Some(off) = text[pos..].find(&open) {
        let start = pos + off;
        let after = start + open.len();
        pos = after;
        // Must be the exact tag (`<link` not `<linkage`).
        if !text[after..].starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/') {
            continue;
        }
        let end = text[after..]
            .find('>')
            .map(|e| after + e)
            .unwrap_or(text.len());
        if let Some(name) = attribute(&text[after..end], "name") {
            let line = text[..start].matches('\n').count() + 1;
            out.entry(name).or_insert(line);
        }
    }
    out
}

/// Names of links whose element contains an `<inertial>` child.
fn links_with_inertial(text: &str) -> HashMap<String, ()> {
    let mut out = HashMap::new();
    let mut pos = 0;
    while let Some(off) = text[pos..].find("<link") {
        let start = pos + off;
        let after = start + 5;
        pos = after;
        if !text[after..].starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/') {
            continue;
        }
        let Some(tag_end) = text[after..].find('>').map(|e| after + e) else {
            break;
        };
        let Some(name) = attribute(&text[after..tag_end], "name") else {
            continue;
        };
        if text[..tag_end].ends_with('/') {
            continue; // <link name="x"/>
        }
        let body_end = text[tag_end..]
            .find("</link>")
            .map(|e| tag_end + e)
            .unwrap_or(text.len());
        if text[tag_end..body_end].contains("<inertial") {
            out.insert(name, ());
        }
    }
    out
}

fn attribute(tag: &str, key: &str) -> Option<String> {
    let mut rest = tag;
    while let Some(k) = rest.find(key) {
        let before_ok = k == 0 || rest[..k].ends_with(|c: char| c.is_whitespace());
        let after = &rest[k + key.len()..];
        let after_trim = after.trim_start();
        if before_ok && after_trim.starts_with('=') {
            let v = after_trim[1..].trim_start();
            let quote = v.chars().next()?;
            if quote == '"' || quote == '\'' {
                let end = v[1..].find(quote)?;
                return Some(v[1..1 + end].to_string());
            }
        }
        rest = &rest[k + key.len()..];
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Urdf> {
        parse(text, Path::new("test.urdf"))
    }

    const CHAIN: &str = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>"#;

    #[test]
    fn parses_chain_with_massless_root() {
        let u = p(CHAIN).unwrap();
        assert_eq!(u.links.len(), 2);
        assert!(u.links[0].massless);
        assert_eq!(u.links[1].mass, 2.0);
        assert_eq!(u.root, 0);
        assert_eq!(u.joints[0].limit, Some((-1.0, 1.0)));
        assert_eq!(u.links[1].line, 4);
        assert_eq!(u.joints[0].line, 8);
    }

    #[test]
    fn rejects_bad_mass_and_inertia() {
        let t = CHAIN.replace("mass value=\"2\"", "mass value=\"0\"");
        let e = p(&t).unwrap_err().to_string();
        assert!(
            e.contains("line 4") && e.contains("'arm'") && e.contains("must be > 0"),
            "{e}"
        );
        let t = CHAIN.replace("izz=\"0.25\"", "izz=\"0.5\"");
        let e = p(&t).unwrap_err().to_string();
        assert!(e.contains("triangle inequality"), "{e}");
        let t = CHAIN.replace("ixx=\"0.1\"", "ixx=\"-0.1\"");
        let e = p(&t).unwrap_err().to_string();
        assert!(e.contains("positive definite"), "{e}");
    }

    #[test]
    fn rejects_structure_errors() {
        let t = CHAIN.replace("<child link=\"arm\"/>", "<child link=\"nope\"/>");
        assert!(
            p(&t)
                .unwrap_err()
                .to_string()
                .contains("child link 'nope' does not exist")
        );
        let two_parents = CHAIN.replace(
            "</robot>",
            r#"<joint name="j2" type="fixed"><parent link="base"/><child link="arm"/></joint></robot>"#,
        );
        let e = p(&two_parents).unwrap_err().to_string();
        assert!(e.contains("two parents"), "{e}");
        let cycle = CHAIN.replace(
            "</robot>",
            r#"<joint name="j2" type="fixed"><parent link="arm"/><child link="base"/></joint></robot>"#,
        );
        let e = p(&cycle).unwrap_err().to_string();
        assert!(e.contains("cycle"), "{e}");
        let e = p("<robot name=\"x\"><link name=\"a\"></robot>")
            .unwrap_err()
            .to_string();
        assert!(e.contains("malformed URDF"), "{e}");
    }

    #[test]
    fn inertia_rotated_into_link_axes() {
        let t = CHAIN.replace(
            "<origin xyz=\"0.1 0 0\" rpy=\"0 0 0\"/><mass",
            "<origin xyz=\"0.1 0 0\" rpy=\"0 0 1.5707963267948966\"/><mass",
        );
        let u = p(&t).unwrap();
        let i = u.links[1].inertia;
        // ixx and iyy swap under a 90° yaw.
        assert!((i.x_axis.x - 0.2).abs() < 1e-12 && (i.y_axis.y - 0.1).abs() < 1e-12);
    }
}
