//! Reading a URDF robot description (with the `urdf-rs` crate) into a checked
//! tree of links and joints, before any joint is merged or locked.
//!
//! Checked here: the XML parses; names are unique; every joint joins two
//! known links; the links form one tree (one root, no link with two
//! parents); numbers are finite; masses are >= 0 and rotational inertias
//! positive semi-definite; a moving joint's axis is not zero. Floating,
//! planar and spherical joints are refused: the model has 1-DoF joints only.

use super::spatial::{Inertia, Transform};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// The kind of a URDF joint the model supports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A hinge with limits; the coordinate is an angle (rad).
    Revolute,
    /// A hinge without limits; the coordinate is an angle (rad), not the
    /// (cos, sin) pair Pinocchio uses.
    Continuous,
    /// A slider; the coordinate is a length (m).
    Prismatic,
    /// No motion: the child link is welded to the parent.
    Fixed,
}

/// One link: its name and its inertia in its own frame.
#[derive(Clone, Debug)]
pub struct Link {
    /// The link's name.
    pub name: String,
    /// Its spatial inertia, in the link frame (zero for a link without
    /// `<inertial>`).
    pub inertia: Inertia,
}

/// What a joint's `<limit>` element gives, where it gives it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// `(lower, upper)` of the coordinate (rad or m): a revolute or
    /// prismatic joint's, where the file gives `lower < upper`; `None` for a
    /// continuous joint (the URDF's position limits do not apply to it).
    pub position: Option<(f64, f64)>,
    /// The largest speed `|q'|` (rad/s or m/s), where the file gives a finite
    /// `velocity > 0`.
    pub velocity: Option<f64>,
}

/// One joint between two links.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// The joint frame (= the child link frame at zero motion) in the parent
    /// link frame.
    pub origin: Transform,
    /// Unit axis in the joint frame (unused for a fixed joint).
    pub axis: Vector3<f64>,
    /// Index of the parent link in [`Description::links`].
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Its `<limit>`, where the file gives one.
    pub limits: JointLimits,
}

/// A checked robot description: links, joints and the tree they form. Only
/// [`read_file`] and [`read_str`] make one, so that its indices are valid.
#[derive(Clone, Debug)]
pub struct Description {
    /// The links, in file order.
    pub(super) links: Vec<Link>,
    /// The joints, in file order.
    pub(super) joints: Vec<Joint>,
    /// The root link (the one that is no joint's child): the fixed base.
    pub(super) root: usize,
    /// For each link, the joints whose parent it is, sorted by joint name.
    pub(super) children: Vec<Vec<usize>>,
}

fn bad(message: impl Into<String>) -> Error {
    Error::config("urdf", message)
}

/// Reads the URDF file at `path`. A file that cannot be read or parsed is an
/// [`Error::Config`] for `urdf_path`; a description that fails a check is one
/// for `urdf`.
pub fn read_file(path: &Path) -> Result<Description> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::config("urdf_path", format!("cannot read {}: {e}", path.display())))?;
    read_str(&text).map_err(|e| match e {
        Error::Config { field, message } if field == "urdf" => {
            Error::config("urdf_path", format!("{}: {message}", path.display()))
        }
        other => other,
    })
}

/// Reads a URDF document.
pub fn read_str(xml: &str) -> Result<Description> {
    let xml = without_empty_textures(xml);
    let robot = urdf_rs::read_from_string(&xml).map_err(|e| bad(format!("not a URDF: {e}")))?;
    from_robot(&robot)
}

/// `xml` without its `<texture>` elements that name no file: urdfdom (and
/// so Pinocchio) reads them as no texture, the parser here would refuse the
/// document, and a material plays no part in the dynamics.
fn without_empty_textures(xml: &str) -> std::borrow::Cow<'_, str> {
    if !xml.contains("<texture") {
        return xml.into();
    }
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(start) = rest.find("<texture") {
        let after = &rest[start + "<texture".len()..];
        let is_tag = after.starts_with(|c: char| c.is_whitespace() || c == '/' || c == '>');
        let Some(close) = after.find('>') else { break };
        let tag = &after[..close];
        let end = if !is_tag || tag.contains("filename") {
            None
        } else if tag.ends_with('/') {
            Some(close + 1)
        } else {
            after[close..]
                .find("</texture>")
                .map(|k| close + k + "</texture>".len())
        };
        match end {
            Some(end) => {
                out.push_str(&rest[..start]);
                rest = &after[end..];
            }
            None => {
                out.push_str(&rest[..start + "<texture".len()]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out.into()
}

fn finite(what: &str, values: &[f64]) -> Result<()> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(bad(format!("{what}: {values:?} must be finite")))
    }
}

fn pose(what: &str, p: &urdf_rs::Pose) -> Result<Transform> {
    finite(&format!("{what} origin xyz"), &p.xyz.0)?;
    finite(&format!("{what} origin rpy"), &p.rpy.0)?;
    Ok(Transform::from_xyz_rpy(p.xyz.0, p.rpy.0))
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia> {
    let what = format!("link '{}'", link.name);
    let i = &link.inertial;
    let frame = pose(&format!("{what} inertial"), &i.origin)?;
    let m = i.mass.value;
    let t = &i.inertia;
    finite(
        &format!("{what} inertia"),
        &[m, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
    )?;
    if m < 0.0 {
        return Err(bad(format!("{what}: mass {m} must be >= 0")));
    }
    let about_com_local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    // A rotational inertia is positive semi-definite; the tolerance allows
    // for the rounding of the six numbers written in the file, relative to
    // the largest moment or to the mass's moment at 1 m (m x 1 m^2), so that a point
    // mass written with rounding noise (1e-35 kg m^2) is one.
    let eigen = about_com_local.symmetric_eigenvalues();
    let scale = eigen.amax().max(m);
    if eigen.min() < -1e-12 * scale.max(f64::MIN_POSITIVE) {
        return Err(bad(format!(
            "{what}: the rotational inertia has a negative principal moment ({})",
            eigen.min()
        )));
    }
    let r = frame.rotation;
    Ok(Inertia::from_com(
        m,
        frame.translation,
        r * about_com_local * r.transpose(),
    ))
}

fn joint_kind(j: &urdf_rs::Joint) -> Result<JointKind> {
    use urdf_rs::JointType as T;
    match j.joint_type {
        T::Revolute => Ok(JointKind::Revolute),
        T::Continuous => Ok(JointKind::Continuous),
        T::Prismatic => Ok(JointKind::Prismatic),
        T::Fixed => Ok(JointKind::Fixed),
        T::Floating | T::Planar | T::Spherical => Err(bad(format!(
            "joint '{}' is {:?}: only revolute, continuous, prismatic and fixed joints \
             are supported (a floating base or a planar or spherical joint is not)",
            j.name, j.joint_type
        ))),
    }
}

/// The limits a `<limit>` element gives a joint of `kind`: urdf-rs reads a
/// missing attribute as 0, so an empty range or a zero speed means none.
fn joint_limits(kind: JointKind, limit: &urdf_rs::JointLimit) -> JointLimits {
    let (lo, hi, v) = (limit.lower, limit.upper, limit.velocity);
    JointLimits {
        position: (matches!(kind, JointKind::Revolute | JointKind::Prismatic)
            && lo.is_finite()
            && hi.is_finite()
            && lo < hi)
            .then_some((lo, hi)),
        velocity: (kind != JointKind::Fixed && v.is_finite() && v > 0.0).then_some(v),
    }
}

fn from_robot(robot: &urdf_rs::Robot) -> Result<Description> {
    if robot.links.is_empty() {
        return Err(bad("the robot has no link"));
    }
    let mut index = HashMap::with_capacity(robot.links.len());
    let mut links = Vec::with_capacity(robot.links.len());
    for (k, l) in robot.links.iter().enumerate() {
        if index.insert(l.name.as_str(), k).is_some() {
            return Err(bad(format!("two links are named '{}'", l.name)));
        }
        links.push(Link {
            name: l.name.clone(),
            inertia: link_inertia(l)?,
        });
    }
    let mut joint_names = HashMap::with_capacity(robot.joints.len());
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    let mut joints = Vec::with_capacity(robot.joints.len());
    for (k, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), k).is_some() {
            return Err(bad(format!("two joints are named '{}'", j.name)));
        }
        let kind = joint_kind(j)?;
        let find = |name: &str, role: &str| {
            index.get(name).copied().ok_or_else(|| {
                bad(format!(
                    "joint '{}': its {role} link '{name}' is not defined",
                    j.name
                ))
            })
        };
        let parent = find(&j.parent.link, "parent")?;
        let child = find(&j.child.link, "child")?;
        if let Some(other) = parent_joint[child] {
            return Err(bad(format!(
                "link '{}' is the child of two joints ('{}' and '{}')",
                links[child].name, robot.joints[other].name, j.name
            )));
        }
        parent_joint[child] = Some(k);
        let what = format!("joint '{}'", j.name);
        let origin = pose(&what, &j.origin)?;
        let axis = Vector3::from(j.axis.xyz.0);
        finite(&format!("{what} axis"), &j.axis.xyz.0)?;
        let norm = axis.norm();
        if kind != JointKind::Fixed && !(norm > 0.0) {
            return Err(bad(format!("{what}: the axis is zero")));
        }
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            origin,
            axis: if norm > 0.0 { axis / norm } else { axis },
            parent,
            child,
            limits: joint_limits(kind, &j.limit),
        });
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&k| parent_joint[k].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(bad("the links form a loop: no link is the root")),
        many => {
            let names: Vec<&str> = many.iter().map(|&k| links[k].name.as_str()).collect();
            return Err(bad(format!(
                "the links form more than one tree: roots {names:?}"
            )));
        }
    };
    // urdfdom, which Pinocchio reads URDFs with, keeps the joints in a map
    // by name: a link's children come in the order of their joints' names.
    let mut children = vec![Vec::new(); links.len()];
    for (k, j) in joints.iter().enumerate() {
        children[j.parent].push(k);
    }
    for c in &mut children {
        c.sort_by(|&a, &b| joints[a].name.as_bytes().cmp(joints[b].name.as_bytes()));
    }
    let description = Description {
        links,
        joints,
        root,
        children,
    };
    // One root and one parent each: the links form a tree unless some lie
    // on a loop apart from the root.
    let reached = description.preorder().len();
    if reached != description.joints.len() {
        return Err(bad(
            "some links form a loop, apart from the tree of the root",
        ));
    }
    Ok(description)
}

impl Description {
    /// The links, in file order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// The joints, in file order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The root link's index in [`Description::links`].
    pub fn root(&self) -> usize {
        self.root
    }

    /// The joints in depth-first order from the root, each link's children
    /// in the order of [`Description::children`]: Pinocchio's order.
    pub fn preorder(&self) -> Vec<usize> {
        let mut order = Vec::with_capacity(self.joints.len());
        let mut stack: Vec<usize> = self.children[self.root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            order.push(j);
            if order.len() > self.joints.len() {
                break;
            }
            stack.extend(self.children[self.joints[j].child].iter().rev());
        }
        order
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(body: &str) -> String {
        format!(r#"<robot name="r">{body}</robot>"#)
    }

    const LINK: &str = r#"<inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;

    fn chain() -> String {
        robot(&format!(
            r#"<link name="a"/><link name="b">{LINK}</link><link name="c">{LINK}</link>
            <link name="d">{LINK}</link>
            <joint name="z" type="revolute"><parent link="a"/><child link="b"/>
              <axis xyz="0 0 2"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="y" type="continuous"><parent link="a"/><child link="c"/></joint>
            <joint name="x" type="prismatic"><parent link="b"/><child link="d"/>
              <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        ))
    }

    #[test]
    fn children_come_in_the_order_of_their_joints_names() {
        let d = read_str(&chain()).unwrap();
        let names: Vec<&str> = d
            .preorder()
            .iter()
            .map(|&j| d.joints[j].name.as_str())
            .collect();
        // y < z, and x hangs under z.
        assert_eq!(names, ["y", "z", "x"]);
        assert_eq!(d.links[d.root].name, "a");
        assert!((d.joints[0].axis - Vector3::z()).amax() < 1e-15);
    }

    #[test]
    fn limits_are_read_where_the_file_gives_them() {
        let d = read_str(&chain()).unwrap();
        let limits = |name: &str| d.joints.iter().find(|j| j.name == name).unwrap().limits;
        let given = JointLimits {
            position: Some((-1.0, 1.0)),
            velocity: Some(1.0),
        };
        assert_eq!(limits("z"), given);
        assert_eq!(limits("x"), given);
        // a continuous joint without <limit>: urdf-rs reads zeros, which mean none
        assert_eq!(limits("y"), JointLimits::default());
        let continuous = read_str(&robot(&format!(
            r#"<link name="a"/><link name="b">{LINK}</link>
            <joint name="w" type="continuous"><parent link="a"/><child link="b"/>
              <limit lower="-6" upper="6" effort="1" velocity="2"/></joint>"#
        )))
        .unwrap();
        // the URDF's position limits do not apply to a continuous joint; its speed does
        assert_eq!(
            continuous.joints[0].limits,
            JointLimits {
                position: None,
                velocity: Some(2.0)
            }
        );
    }

    fn message(xml: &str) -> String {
        match read_str(xml) {
            Err(Error::Config { field, message }) => {
                assert_eq!(field, "urdf");
                message
            }
            other => panic!("expected a config error, got {other:?}"),
        }
    }

    #[test]
    fn textures_without_a_file_are_dropped_and_others_kept() {
        let xml = concat!(
            "<a><texture/><texture /><texture></texture><texture filename='t.png'/>",
            "<textures/><texture\n/></a>"
        );
        assert_eq!(
            without_empty_textures(xml),
            "<a><texture filename='t.png'/><textures/></a>"
        );
        assert_eq!(without_empty_textures("<a><texture"), "<a><texture");
    }

    #[test]
    fn bad_descriptions_are_refused_with_a_reason() {
        assert!(message("<robot").contains("not a URDF"));
        assert!(message(&robot("")).contains("no link"));
        let two_roots = robot(r#"<link name="a"/><link name="b"/>"#);
        assert!(message(&two_roots).contains("more than one tree"));
        let floating = robot(
            r#"<link name="a"/><link name="b"/>
            <joint name="f" type="floating"><parent link="a"/><child link="b"/></joint>"#,
        );
        assert!(
            message(&floating).contains("Floating"),
            "{}",
            message(&floating)
        );
        let unknown = robot(
            r#"<link name="a"/>
            <joint name="f" type="fixed"><parent link="a"/><child link="zz"/></joint>"#,
        );
        assert!(message(&unknown).contains("'zz' is not defined"));
        let negative = robot(
            r#"<link name="a"><inertial><mass value="-1"/>
            <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
        );
        assert!(message(&negative).contains("must be >= 0"));
        let indefinite = robot(
            r#"<link name="a"><inertial><mass value="1"/>
            <inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
        );
        assert!(message(&indefinite).contains("negative principal moment"));
        let zero_axis = robot(
            r#"<link name="a"/><link name="b"/>
            <joint name="f" type="continuous"><parent link="a"/><child link="b"/>
            <axis xyz="0 0 0"/></joint>"#,
        );
        assert!(message(&zero_axis).contains("axis is zero"));
        let looped = robot(
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="f" type="fixed"><parent link="b"/><child link="c"/></joint>
            <joint name="g" type="fixed"><parent link="c"/><child link="b"/></joint>"#,
        );
        assert!(message(&looped).contains("loop"));
        let twice = robot(
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="g" type="fixed"><parent link="c"/><child link="b"/></joint>"#,
        );
        assert!(message(&twice).contains("child of two joints"));
    }

    #[test]
    fn a_missing_file_names_the_path() {
        match read_file(Path::new("/nonexistent/robot.urdf")) {
            Err(Error::Config { field, message }) => {
                assert_eq!(field, "urdf_path");
                assert!(message.contains("/nonexistent/robot.urdf"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
}
