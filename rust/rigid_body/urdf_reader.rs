//! Reading a URDF robot description (with the `urdf-rs` crate) into a checked
//! tree of links and joints, before any joint is merged or locked.
//!
//! Checked here: the file is a regular file of at most [`MAX_FILE_BYTES`];
//! the XML parses; names are unique; every joint joins two known links; the
//! links form one tree (one root, no link with two parents); numbers are
//! finite; masses are >= 0 (to rounding); a moving joint's axis is not zero.
//! Floating, planar and spherical joints are refused: the model has 1-DoF
//! joints only. A link's rotational inertia is judged by [`Link::inertia`]
//! when the model is built, and only for the links that move.

use super::spatial::{Inertia, Transform};
use crate::error::{Error, Num, Result};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// The largest URDF file read (bytes): 64 MiB. The largest of
/// example-robot-data's files (TIAGo with two arms) has 0.2 MB, so this is
/// some 300 times what a real robot needs while keeping a wrong path (a log,
/// a disk image) from filling memory.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Rounding, as a fraction of a link's scale (see [`Link::scale`]): a
/// principal moment below zero by at most this much, or a triangle
/// inequality broken by at most this much, is the rounding of the numbers
/// written in the file and passes without a word (a negative moment is
/// clamped to 0). A negative mass is rounding within this fraction of the
/// heaviest link's mass.
pub const ROUNDING_RTOL: f64 = 1e-9;

/// The most a principal moment may lie below zero, as a fraction of its
/// link's scale: 1%. Up to it the moment is clamped to 0 (the nearest
/// positive semi-definite inertia) and the file is noted as physically
/// wrong, as the link's part in `D` changes by less than that (Romeo's hips
/// lie 0.56% below, and Pinocchio and MuJoCo simulate them); beyond it the
/// file is refused, wrong at the link's own scale.
pub const INERTIA_RTOL: f64 = 1e-2;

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

/// One link: its name and its mass properties as the file gives them.
#[derive(Clone, Debug)]
pub struct Link {
    /// The link's name.
    pub name: String,
    /// Its mass (kg; 0 for a link without `<inertial>`).
    pub mass: f64,
    /// The inertial frame (its origin the centre of mass) in the link frame.
    pub frame: Transform,
    /// The rotational inertia about the centre of mass, in the inertial
    /// frame (kg m^2), as written: not yet judged (see [`Link::inertia`]).
    pub about_com: Matrix3<f64>,
    /// The link's length (m): the longest of the distances from its frame's
    /// origin to its centre of mass and to its child joints' origins, and of
    /// its own joint's offset from its parent's frame.
    pub size: f64,
    /// The radius (m) of its first `<collision>` cylinder, where it has one
    /// (a wheel's rolling radius by default).
    pub cylinder_radius: Option<f64>,
}

/// A link's rotational inertia, judged: as written, clamped from rounding,
/// or physically wrong (each principal moment >= 0, but two of them sum to
/// less than the third: no body has them, though the dynamics are defined).
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    /// The spatial inertia to use, in the link frame.
    pub inertia: Inertia,
    /// What is physically wrong with it, naming the link and the values;
    /// `None` where nothing is.
    pub note: Option<String>,
}

impl Link {
    /// The scale its inertia is judged at (kg m^2): the largest of its
    /// principal moments `mu` and of `m size^2`.
    pub fn scale(&self, mu: &Vector3<f64>) -> f64 {
        mu.amax().max(self.mass * self.size * self.size)
    }

    /// Its spatial inertia in the link frame, judged at the link's scale
    /// `s` ([`Link::scale`]): a principal moment below zero by at most
    /// [`INERTIA_RTOL`] `s` is clamped to 0 (the nearest positive
    /// semi-definite inertia), with a note unless it is rounding
    /// ([`ROUNDING_RTOL`]); one below that is refused, as the file is wrong
    /// at the link's own scale. Principal moments that break the triangle
    /// inequality (`I1 + I2 >= I3`) beyond rounding are kept, with a note.
    pub fn inertia(&self) -> Result<Judged> {
        self.inertia_at(0.0)
    }

    /// [`Link::inertia`] judged at the larger of the link's scale and
    /// `floor` (kg m^2): a link welded to a moving body is part of that
    /// body, and its inertia is judged at the body's scale.
    pub fn inertia_at(&self, floor: f64) -> Result<Judged> {
        let eigen = self.about_com.symmetric_eigen();
        let mu = eigen.eigenvalues;
        let scale = self.scale(&mu).max(floor);
        let lowest = mu.min();
        if lowest < -INERTIA_RTOL * scale {
            return Err(bad(format!(
                "link '{}': the rotational inertia has a principal moment of {} kg m^2, \
                 negative at the link's scale ({} kg m^2: its largest moment, or its \
                 mass times its length {} m squared, or the moving body's it is welded to)",
                self.name,
                Num(lowest),
                Num(scale),
                Num(self.size)
            )));
        }
        let rounding = ROUNDING_RTOL * scale;
        let mut notes = Vec::new();
        let about_com = if lowest < 0.0 {
            if lowest < -rounding {
                notes.push(format!(
                    "a principal moment of {} kg m^2, clamped to 0 ({:.2}% of the link's \
                     scale, {} kg m^2)",
                    Num(lowest),
                    -100.0 * lowest / scale,
                    Num(scale)
                ));
            }
            let clamped = mu.map(|x| x.max(0.0));
            let v = &eigen.eigenvectors;
            let m = v * Matrix3::from_diagonal(&clamped) * v.transpose();
            (m + m.transpose()) * 0.5
        } else {
            self.about_com
        };
        let mut sorted: Vec<f64> = mu.iter().map(|x| x.max(0.0)).collect();
        sorted.sort_by(f64::total_cmp);
        if sorted[0] + sorted[1] < sorted[2] - rounding {
            notes.push(format!(
                "principal moments {}, {}, {} kg m^2 break the triangle inequality (the \
                 two smaller must sum to at least the largest)",
                Num(sorted[0]),
                Num(sorted[1]),
                Num(sorted[2])
            ));
        }
        let note = (!notes.is_empty()).then(|| {
            format!(
                "link '{}': {}: no body has this inertia",
                self.name,
                notes.join("; ")
            )
        });
        let r = self.frame.rotation;
        Ok(Judged {
            inertia: Inertia::from_com(
                self.mass,
                self.frame.translation,
                r * about_com * r.transpose(),
            ),
            note,
        })
    }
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

/// The text of the file at `path`, or why it cannot be had (the reason
/// alone, without the path). Only a regular file is read, and at most
/// [`MAX_FILE_BYTES`] of it, so that a FIFO (which would block), a device
/// (`/dev/zero`, which never ends) or a file that grows while it is read is
/// refused rather than waited on or read until memory runs out.
pub fn read_text(path: &Path) -> std::result::Result<String, String> {
    use std::io::Read;
    let io = |e: std::io::Error| match e.kind() {
        std::io::ErrorKind::NotFound => "file not found".to_string(),
        std::io::ErrorKind::IsADirectory => "is a directory, not a URDF file".to_string(),
        _ => e.to_string(),
    };
    let not_regular = |meta: &std::fs::Metadata| {
        if meta.is_dir() {
            Err("is a directory, not a URDF file".to_string())
        } else if !meta.is_file() {
            Err("not a regular file (a FIFO, a device or a socket is not read)".to_string())
        } else {
            Ok(())
        }
    };
    not_regular(&std::fs::metadata(path).map_err(io)?)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    // Opened without blocking, so that a FIFO put in the file's place after
    // the check above is caught by the second check rather than waited on.
    #[cfg(target_os = "linux")]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    let file = options.open(path).map_err(io)?;
    not_regular(&file.metadata().map_err(io)?)?;
    let too_large = || {
        format!(
            "more than {} MiB, the most a URDF file may have",
            MAX_FILE_BYTES >> 20
        )
    };
    if file.metadata().map_err(io)?.len() > MAX_FILE_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large());
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        format!(
            "not UTF-8 text (byte 0x{:02x} at offset {at})",
            e.as_bytes()[at]
        )
    })
}

/// Reads the URDF file at `path` ([`read_text`]). A file that cannot be
/// read or parsed, or a description that fails a check, is an
/// [`Error::Config`] for `path`, its message led by the path.
pub fn read_file(path: &Path) -> Result<Description> {
    let shown = path.display();
    let text = read_text(path).map_err(|why| Error::config("path", format!("{shown}: {why}")))?;
    read_str(&text).map_err(|e| match e {
        Error::Config { field, message } if field == "urdf" => {
            Error::config("path", format!("{shown}: {message}"))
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

/// A link's mass properties, checked for what is broken at any scale
/// (non-finite numbers, a negative mass); its length is filled in later.
fn link_of(link: &urdf_rs::Link) -> Result<Link> {
    let what = format!("link '{}'", link.name);
    let i = &link.inertial;
    let frame = pose(&format!("{what} inertial"), &i.origin)?;
    let m = i.mass.value;
    let t = &i.inertia;
    finite(
        &format!("{what} inertia"),
        &[m, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
    )?;
    Ok(Link {
        name: link.name.clone(),
        mass: m,
        frame,
        about_com: Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        ),
        size: frame.translation.norm(),
        cylinder_radius: link.collision.iter().find_map(|c| match c.geometry {
            urdf_rs::Geometry::Cylinder { radius, .. } => Some(radius),
            _ => None,
        }),
    })
}

/// Negative masses: one no more negative than [`ROUNDING_RTOL`] times the
/// heaviest link's mass is rounding, and is 0; any other is refused.
fn check_masses(links: &mut [Link]) -> Result<()> {
    let heaviest = links.iter().fold(0.0f64, |m, l| m.max(l.mass));
    for l in links {
        if l.mass < 0.0 {
            if l.mass >= -ROUNDING_RTOL * heaviest {
                l.mass = 0.0;
            } else {
                return Err(bad(format!(
                    "link '{}': mass {} kg must be >= 0",
                    l.name,
                    Num(l.mass)
                )));
            }
        }
    }
    Ok(())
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
        links.push(link_of(l)?);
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
        finite(&format!("{what} axis"), &j.axis.xyz.0)?;
        let axis = match crate::linalg::direction(&Vector3::from(j.axis.xyz.0)) {
            Some(unit) => unit,
            // A fixed joint's axis is never used.
            None if kind == JointKind::Fixed => Vector3::z(),
            None => return Err(bad(format!("{what}: the axis is zero"))),
        };
        let offset = origin.translation.norm();
        links[parent].size = links[parent].size.max(offset);
        links[child].size = links[child].size.max(offset);
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            origin,
            axis,
            parent,
            child,
            limits: joint_limits(kind, &j.limit),
        });
    }
    check_masses(&mut links)?;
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
    /// Every link's mass scaled by `mass` and its rotational inertia about
    /// its centre of mass by `inertia` (a nominal model's, or a plant
    /// heavier than its file).
    pub fn scale_links(&mut self, mass: f64, inertia: f64) {
        for link in &mut self.links {
            link.mass *= mass;
            link.about_com *= inertia;
        }
    }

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

    fn file_message(path: &Path) -> String {
        match read_file(path) {
            Err(Error::Config { field, message }) => {
                assert_eq!(field, "path");
                assert!(
                    message.starts_with(&path.display().to_string()),
                    "{message}"
                );
                message
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_missing_file_names_the_path() {
        let message = file_message(Path::new("/nonexistent/robot.urdf"));
        assert!(message.contains("file not found"), "{message}");
    }

    /// A FIFO, a device or a directory is refused at once (none is waited
    /// on or read to its end), and a file is read up to the limit only.
    #[cfg(target_os = "linux")]
    #[test]
    fn only_regular_files_of_bounded_size_are_read() {
        let dir = std::env::temp_dir().join(format!("mf-urdf-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("robot.urdf");
        let _ = std::fs::remove_file(&fifo);
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: `c` is a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        assert!(file_message(&fifo).contains("not a regular file"));
        // Through a symbolic link, too.
        let link = dir.join("link.urdf");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&fifo, &link).unwrap();
        assert!(file_message(&link).contains("not a regular file"));
        // A device, refused from its kind alone (as `/dev/zero` is: it is
        // never read, so this test cannot fill memory if the check fails).
        assert!(file_message(Path::new("/dev/null")).contains("not a regular file"));
        assert!(file_message(&dir).contains("is a directory"));
        // A sparse file one byte over the limit: refused without reading it.
        let big = dir.join("big.urdf");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_FILE_BYTES + 1).unwrap();
        let message = file_message(&big);
        assert!(message.contains("more than 64 MiB"), "{message}");
        f.set_len(3).unwrap();
        std::fs::write(&big, b"<r\xff>").unwrap();
        assert!(file_message(&big).contains("not UTF-8 text (byte 0xff at offset 2)"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn arm(inertia: &str, mass: &str) -> String {
        robot(&format!(
            r#"<link name="base"><inertial><mass value="1"/>
              <inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
            <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="{mass}"/>
              <inertia {inertia}/></inertial></link>
            <link name="sensor"><inertial><mass value="1e-6"/>
              <inertia ixx="2.371e-8" ixy="6.119e-8" ixz="1.179e-8" iyy="2.833e-8"
                iyz="7.74e-9" izz="3.849e-8"/></inertial></link>
            <joint name="bolt" type="fixed"><parent link="base"/><child link="sensor"/></joint>
            <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
              <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        ))
    }

    fn judged(xml: &str) -> Result<Judged> {
        let d = read_str(xml)?;
        let k = d.links.iter().position(|l| l.name == "arm").unwrap();
        d.links[k].inertia()
    }

    /// An inertia is judged at the link's scale: a principal moment below
    /// zero by rounding is clamped, one below zero at the link's scale is
    /// refused, a triangle inequality broken is noted; the links that do
    /// not move (the root, a sensor bolted to it) are not judged at all.
    #[test]
    fn inertias_are_judged_at_the_scale_of_their_link() {
        let sound = judged(&arm(
            r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
            "2",
        ));
        let sound = sound.unwrap();
        assert_eq!(sound.note, None);
        assert_eq!(sound.inertia.mass, 2.0);
        // -1e-10 against a largest moment of 1: rounding, clamped to 0.
        let xml = arm(
            r#"ixx="-1e-10" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
            "2",
        );
        let clamped = judged(&xml).unwrap();
        let diagonal = Matrix3::from_diagonal(&Vector3::new(0.0, 1.0, 1.0));
        let want = Inertia::from_com(2.0, Vector3::new(0.5, 0.0, 0.0), diagonal);
        assert!((clamped.inertia.rotational - want.rotational).amax() < 1e-15);
        assert_eq!(clamped.note, None);
        // -1e-3: beyond rounding, within 1%: clamped, and noted.
        let xml = arm(
            r#"ixx="-1e-3" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
            "2",
        );
        let clamped = judged(&xml).unwrap();
        assert!((clamped.inertia.rotational - want.rotational).amax() < 1e-15);
        let note = clamped.note.unwrap();
        assert!(
            note.contains("link 'arm'") && note.contains("-0.001 kg m^2, clamped"),
            "{note}"
        );
        // A point mass: its scale is m size^2 = 2 x 0.5^2 = 0.5 kg m^2.
        let xml = arm(
            r#"ixx="-4e-3" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
            "2",
        );
        assert!(judged(&xml).unwrap().note.unwrap().contains("0.80%"));
        for bad in [
            r#"ixx="-6e-3" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
            r#"ixx="-0.02" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
            r#"ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1""#,
            r#"ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
        ] {
            let message = match judged(&arm(bad, "2")) {
                Err(Error::Config { message, .. }) => message,
                other => panic!("{other:?}"),
            };
            assert!(message.contains("link 'arm'"), "{message}");
            assert!(
                message.contains("negative at the link's scale"),
                "{message}"
            );
        }
        let note = judged(&arm(
            r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3""#,
            "2",
        ))
        .unwrap()
        .note
        .unwrap();
        assert!(
            note.contains("link 'arm'") && note.contains("triangle"),
            "{note}"
        );
        assert!(note.contains("1, 1, 3 kg m^2"), "{note}");
        // A mass below zero by rounding of the heaviest is 0; beyond, refused.
        let xml = arm(
            r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
            "-1e-10",
        );
        assert_eq!(judged(&xml).unwrap().inertia.mass, 0.0);
        let xml = arm(
            r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
            "-1e-3",
        );
        assert!(message(&xml).contains("must be >= 0"));
        let xml = arm(r#"ixx="NaN" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#, "1");
        assert!(message(&xml).contains("must be finite"));

        use crate::rigid_body::{Model, Options};
        let bad = arm(r#"ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#, "2");
        assert!(Model::from_urdf_str(&bad, &Options::new("arm")).is_err());
        // Locked, the arm no longer moves: its inertia plays no part.
        let mut locked = Options::new("arm");
        locked.locked.push(("j".into(), 0.5));
        assert_eq!(Model::from_urdf_str(&bad, &locked).unwrap().nq(), 0);
        let wrong = arm(r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3""#, "2");
        let model = Model::from_urdf_str(&wrong, &Options::new("arm")).unwrap();
        assert_eq!(model.notes().len(), 1);
        assert!(model.notes()[0].starts_with("link 'arm'"));
    }

    /// A joint axis is a direction at any scale a double holds.
    #[test]
    fn joint_axes_at_extreme_scales_are_unit() {
        for xyz in [
            "0 0 2e-162",
            "0 0 1e160",
            "0 0 5e-324",
            "0 0 1.7e308",
            "0 0 1",
        ] {
            let xml = robot(&format!(
                r#"<link name="a"/><link name="b"/>
                <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
                <axis xyz="{xyz}"/></joint>"#
            ));
            let d = read_str(&xml).unwrap();
            assert!((d.joints[0].axis - Vector3::z()).amax() < 1e-15, "{xyz}");
        }
        for xyz in ["0 0 0", "0 0 -0"] {
            let xml = robot(&format!(
                r#"<link name="a"/><link name="b"/>
                <joint name="j" type="prismatic"><parent link="a"/><child link="b"/>
                <axis xyz="{xyz}"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#
            ));
            assert!(message(&xml).contains("the axis is zero"), "{xyz}");
        }
    }
}
