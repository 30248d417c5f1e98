//! Reading a URDF's XML (roxmltree) into plain links and joints, every element with its
//! `file:line:column`. Values are checked here only for form (numbers, vectors, known joint
//! types); the physics is checked by [`super::tree`].

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use roxmltree::{Document, Node};

use crate::model_file::annotations::Shape;
use crate::model_file::error::{Location, ModelFileError};

/// A URDF `<robot>`: its name, links and joints in file order.
#[derive(Debug)]
pub(crate) struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

/// A `<visual>`: its pose in the link frame, its shape (a mesh's `filename` as written) and
/// its colour.
pub(crate) type LinkVisual = (Isometry3<f64>, Shape, Option<[f64; 4]>);

/// A `<link>`.
#[derive(Debug)]
pub(crate) struct Link {
    pub name: String,
    pub at: Location,
    pub inertial: Option<Inertial>,
    /// The `filename` of every `<mesh>` of its `<visual>` and `<collision>` elements.
    pub meshes: Vec<(String, Location)>,
    /// Its `<visual>` elements: pose in the link frame, shape (a mesh's `filename` as written)
    /// and colour.
    pub visuals: Vec<LinkVisual>,
}

/// A link's `<inertial>`: the centre-of-mass frame in the link frame, the mass and the
/// inertia about the CoM in that frame's axes.
#[derive(Debug)]
pub(crate) struct Inertial {
    pub origin: Isometry3<f64>,
    pub mass: f64,
    pub mass_at: Location,
    pub inertia: Matrix3<f64>,
    pub inertia_at: Location,
}

/// A URDF joint type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

impl Kind {
    /// The URDF spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
            Self::Floating => "floating",
            Self::Planar => "planar",
        }
    }
}

/// A joint's `<limit>`, the attributes it gives.
#[derive(Debug)]
pub(crate) struct Limit {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub velocity: Option<f64>,
    pub effort: Option<f64>,
    pub at: Location,
}

/// A joint's `<mimic>`.
#[derive(Debug)]
pub(crate) struct Mimic {
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// A `<joint>`.
#[derive(Debug)]
pub(crate) struct Joint {
    pub name: String,
    pub kind: Kind,
    pub at: Location,
    pub parent: String,
    pub parent_at: Location,
    pub child: String,
    pub child_at: Location,
    /// The joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// The axis in the joint frame, as written (`None` without `<axis>`).
    pub axis: Option<(Vector3<f64>, Location)>,
    pub limit: Option<Limit>,
    pub mimic: Option<Mimic>,
}

/// Where `node` starts in `doc`'s text.
fn location(doc: &Document<'_>, node: Node<'_, '_>, origin: &str) -> Location {
    let pos = doc.text_pos_at(node.range().start);
    Location {
        origin: origin.to_owned(),
        line: pos.row as usize,
        column: pos.col as usize,
    }
}

/// Reads the URDF `text`; `origin` names it in errors.
pub(crate) fn read(text: &str, origin: &str) -> Result<Robot, ModelFileError> {
    let doc = Document::parse(text).map_err(|e| {
        let pos = e.pos();
        ModelFileError::Format {
            at: Location {
                origin: origin.to_owned(),
                line: pos.row as usize,
                column: pos.col as usize,
            },
            message: format!("not well-formed XML: {e}"),
        }
    })?;
    let reader = Reader { doc: &doc, origin };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(reader.error(
            root,
            format!(
                "the root element is <{}>; a URDF's is <robot>",
                root.tag_name().name()
            ),
        ));
    }
    let name = root.attribute("name").unwrap_or_default().to_owned();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    // Named materials of the robot, for a link's `<material name="…"/>`.
    let materials: Vec<(String, [f64; 4])> = root
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "material")
        .filter_map(|m| Some((m.attribute("name")?.to_owned(), reader.color(m).ok()??)))
        .collect();
    for node in root.children().filter(Node::is_element) {
        match node.tag_name().name() {
            "link" => links.push(reader.link(node, &materials)?),
            "joint" => joints.push(reader.joint(node)?),
            _ => {}
        }
    }
    Ok(Robot {
        name,
        links,
        joints,
    })
}

/// The document being read, to locate its elements.
struct Reader<'d, 'i> {
    doc: &'d Document<'i>,
    origin: &'d str,
}

impl Reader<'_, '_> {
    fn at(&self, node: Node<'_, '_>) -> Location {
        location(self.doc, node, self.origin)
    }

    fn error(&self, node: Node<'_, '_>, message: String) -> ModelFileError {
        ModelFileError::Format {
            at: self.at(node),
            message,
        }
    }

    /// The attribute `name` of `node`, required; `what` names the element in the message.
    fn required<'n>(
        &self,
        node: Node<'n, '_>,
        name: &str,
        what: &str,
    ) -> Result<&'n str, ModelFileError> {
        node.attribute(name).ok_or_else(|| {
            self.error(
                node,
                format!("{what}: <{}> has no `{name}`", node.tag_name().name()),
            )
        })
    }

    /// The first child element called `tag`.
    fn child<'n, 'i>(node: Node<'n, 'i>, tag: &str) -> Option<Node<'n, 'i>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }

    /// The finite numbers of attribute `name` (`count` of them), if given.
    fn numbers<const N: usize>(
        &self,
        node: Node<'_, '_>,
        name: &str,
        what: &str,
    ) -> Result<Option<[f64; N]>, ModelFileError> {
        let Some(value) = node.attribute(name) else {
            return Ok(None);
        };
        let parsed: Result<Vec<f64>, _> = value.split_whitespace().map(str::parse).collect();
        match parsed {
            Ok(v) if v.len() == N && v.iter().all(|x: &f64| x.is_finite()) => {
                let mut out = [0.0; N];
                out.copy_from_slice(&v);
                Ok(Some(out))
            }
            _ => Err(self.error(
                node,
                format!(
                    "{what}: <{} {name}=\"{value}\"> must be {N} finite number(s)",
                    node.tag_name().name()
                ),
            )),
        }
    }

    /// The pose of an `<origin>` child of `node` (identity if absent): `xyz` then the fixed-axis
    /// roll, pitch, yaw `rpy`, `R = R_z(yaw) R_y(pitch) R_x(roll)`.
    fn origin(&self, node: Node<'_, '_>, what: &str) -> Result<Isometry3<f64>, ModelFileError> {
        let Some(origin) = Self::child(node, "origin") else {
            return Ok(Isometry3::identity());
        };
        let xyz = self.numbers::<3>(origin, "xyz", what)?.unwrap_or_default();
        let [r, p, y] = self.numbers::<3>(origin, "rpy", what)?.unwrap_or_default();
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(r, p, y));
        Ok(Isometry3::from_parts(
            Translation3::from(Vector3::from(xyz)),
            rotation,
        ))
    }

    /// The `rgba` of a `<material>`'s `<color>`, if it has one.
    fn color(&self, material: Node<'_, '_>) -> Result<Option<[f64; 4]>, ModelFileError> {
        match Self::child(material, "color") {
            None => Ok(None),
            Some(c) => self.numbers::<4>(c, "rgba", "a material"),
        }
    }

    /// A `<visual>`'s pose, shape and colour; `None` for a geometry URDF does not define.
    fn visual(
        &self,
        node: Node<'_, '_>,
        what: &str,
        materials: &[(String, [f64; 4])],
    ) -> Result<Option<LinkVisual>, ModelFileError> {
        let Some(geometry) = Self::child(node, "geometry") else {
            return Ok(None);
        };
        let Some(shape) = geometry.children().find(Node::is_element) else {
            return Ok(None);
        };
        let one = |key: &str| -> Result<f64, ModelFileError> {
            let [v] = self.numbers::<1>(shape, key, what)?.ok_or_else(|| {
                self.error(
                    shape,
                    format!("{what}: <{}> has no `{key}`", shape.tag_name().name()),
                )
            })?;
            Ok(v)
        };
        let shape = match shape.tag_name().name() {
            "box" => Shape::Box(
                self.numbers::<3>(shape, "size", what)?
                    .ok_or_else(|| self.error(shape, format!("{what}: <box> has no `size`")))?,
            ),
            "cylinder" => Shape::Cylinder {
                radius: one("radius")?,
                length: one("length")?,
            },
            "sphere" => Shape::Sphere(one("radius")?),
            "mesh" => Shape::Mesh {
                url: self.required(shape, "filename", what)?.to_owned(),
                scale: self.numbers::<3>(shape, "scale", what)?.unwrap_or([1.0; 3]),
            },
            _ => return Ok(None),
        };
        let color = match Self::child(node, "material") {
            None => None,
            Some(m) => match self.color(m)? {
                Some(c) => Some(c),
                None => m
                    .attribute("name")
                    .and_then(|n| materials.iter().find(|(k, _)| k == n))
                    .map(|(_, c)| *c),
            },
        };
        Ok(Some((self.origin(node, what)?, shape, color)))
    }

    fn link(
        &self,
        node: Node<'_, '_>,
        materials: &[(String, [f64; 4])],
    ) -> Result<Link, ModelFileError> {
        let name = self.required(node, "name", "a link")?.to_owned();
        let what = format!("link `{name}`");
        let inertial = match Self::child(node, "inertial") {
            None => None,
            Some(inertial) => Some(self.inertial(inertial, &what)?),
        };
        let mut meshes = Vec::new();
        for part in node
            .children()
            .filter(|c| matches!(c.tag_name().name(), "visual" | "collision"))
        {
            let mesh = Self::child(part, "geometry").and_then(|g| Self::child(g, "mesh"));
            if let Some(mesh) = mesh {
                let file = self.required(mesh, "filename", &what)?;
                meshes.push((file.to_owned(), self.at(mesh)));
            }
        }
        let mut visuals = Vec::new();
        for v in node.children().filter(|c| c.tag_name().name() == "visual") {
            visuals.extend(self.visual(v, &what, materials)?);
        }
        Ok(Link {
            name,
            at: self.at(node),
            inertial,
            meshes,
            visuals,
        })
    }

    fn inertial(&self, node: Node<'_, '_>, what: &str) -> Result<Inertial, ModelFileError> {
        let origin = self.origin(node, what)?;
        let mass_node = Self::child(node, "mass")
            .ok_or_else(|| self.error(node, format!("{what}: <inertial> has no <mass>")))?;
        let [mass] = self
            .numbers::<1>(mass_node, "value", what)?
            .ok_or_else(|| self.error(mass_node, format!("{what}: <mass> has no `value`")))?;
        let inertia_node = Self::child(node, "inertia")
            .ok_or_else(|| self.error(node, format!("{what}: <inertial> has no <inertia>")))?;
        let entry = |key: &str| -> Result<f64, ModelFileError> {
            let [v] = self.numbers::<1>(inertia_node, key, what)?.ok_or_else(|| {
                self.error(inertia_node, format!("{what}: <inertia> has no `{key}`"))
            })?;
            Ok(v)
        };
        let (ixx, ixy, ixz) = (entry("ixx")?, entry("ixy")?, entry("ixz")?);
        let (iyy, iyz, izz) = (entry("iyy")?, entry("iyz")?, entry("izz")?);
        Ok(Inertial {
            origin,
            mass,
            mass_at: self.at(mass_node),
            inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
            inertia_at: self.at(inertia_node),
        })
    }

    fn joint(&self, node: Node<'_, '_>) -> Result<Joint, ModelFileError> {
        let name = self.required(node, "name", "a joint")?.to_owned();
        let what = format!("joint `{name}`");
        let kind = match self.required(node, "type", &what)? {
            "revolute" => Kind::Revolute,
            "continuous" => Kind::Continuous,
            "prismatic" => Kind::Prismatic,
            "fixed" => Kind::Fixed,
            "floating" => Kind::Floating,
            "planar" => Kind::Planar,
            other => {
                return Err(self.error(
                    node,
                    format!(
                        "{what}: unknown joint type `{other}`: URDF has revolute, continuous, \
                         prismatic, fixed, floating and planar"
                    ),
                ));
            }
        };
        let link_of = |tag: &str| -> Result<(String, Location), ModelFileError> {
            let element = Self::child(node, tag)
                .ok_or_else(|| self.error(node, format!("{what}: no <{tag}> link")))?;
            let link = self.required(element, "link", &what)?;
            Ok((link.to_owned(), self.at(element)))
        };
        let (parent, parent_at) = link_of("parent")?;
        let (child, child_at) = link_of("child")?;
        let axis = match Self::child(node, "axis") {
            None => None,
            Some(a) => {
                let xyz = self
                    .numbers::<3>(a, "xyz", &what)?
                    .ok_or_else(|| self.error(a, format!("{what}: <axis> has no `xyz`")))?;
                Some((Vector3::from(xyz), self.at(a)))
            }
        };
        let limit = match Self::child(node, "limit") {
            None => None,
            Some(l) => {
                let get = |key| -> Result<Option<f64>, ModelFileError> {
                    Ok(self.numbers::<1>(l, key, &what)?.map(|[v]| v))
                };
                Some(Limit {
                    lower: get("lower")?,
                    upper: get("upper")?,
                    velocity: get("velocity")?,
                    effort: get("effort")?,
                    at: self.at(l),
                })
            }
        };
        let mimic = match Self::child(node, "mimic") {
            None => None,
            Some(m) => Some(Mimic {
                joint: self.required(m, "joint", &what)?.to_owned(),
                multiplier: self
                    .numbers::<1>(m, "multiplier", &what)?
                    .map_or(1.0, |[v]| v),
                offset: self.numbers::<1>(m, "offset", &what)?.map_or(0.0, |[v]| v),
            }),
        };
        Ok(Joint {
            origin: self.origin(node, &what)?,
            name,
            kind,
            at: self.at(node),
            parent,
            parent_at,
            child,
            child_at,
            axis,
            limit,
            mimic,
        })
    }
}
