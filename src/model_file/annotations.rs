//! What a model file carries beside the dynamics: named frames fixed to bodies (a URDF's links,
//! a tool centre point), joint limits, mimic couplings and the bodies' visual geometry. The dynamics never read them, so
//! they live here, in the model-file layer, not in `smm_dynamics::Model`.

use dq::DualQuaternion;
use smm_dynamics::Workspace;

/// A named frame fixed to a body: a URDF link's frame (a link merged into its parent by a
/// fixed joint keeps its frame this way, e.g. a tool centre point).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Name, unique among frames.
    pub name: String,
    /// Index of the body it is fixed to.
    pub body: usize,
    /// Its pose in that body's frame, `q_{f/o_b}`.
    pub pose: DualQuaternion,
}

impl Frame {
    /// The frames named `(name, body name, pose in the body's frame)` on `model` (a body the
    /// model does not have reads as the base: the assemblers only name bodies they built).
    pub(crate) fn on_bodies(
        model: &smm_dynamics::Model,
        named: Vec<(String, String, nalgebra::Isometry3<f64>)>,
    ) -> Vec<Frame> {
        named
            .into_iter()
            .map(|(name, body, pose)| Frame {
                name,
                body: model.body_index(&body).unwrap_or(0),
                pose: pose.into(),
            })
            .collect()
    }

    /// Its inertial pose `q_{f/I} = q_{o_b/I} q_{f/o_b}`, from the body poses of `ws`
    /// (after `smm_dynamics::forward_kinematics`).
    pub fn inertial_pose(&self, ws: &Workspace) -> DualQuaternion {
        ws.body_pose(self.body) * self.pose
    }
}

/// A joint's limits as its file gives them (SI: rad or m, rad/s or m/s, N m or N); `None`
/// where the file gives none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// Lowest position.
    pub lower: Option<f64>,
    /// Highest position.
    pub upper: Option<f64>,
    /// Largest speed, both ways.
    pub velocity: Option<f64>,
    /// Largest actuation (torque or force), both ways.
    pub effort: Option<f64>,
}

/// A URDF `<mimic>`: `Γ_joint = multiplier · Γ_leader + offset`. Imported as independent joints
/// (Pinocchio's parser's default), the coupling recorded; enforced by the dynamics
/// ([`smm_dynamics::Model::couplings`]) when the URDF is mounted with `mimic = "coupled"`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The mimicking joint.
    pub joint: String,
    /// The joint it follows.
    pub leader: String,
    /// Factor on the leader's position.
    pub multiplier: f64,
    /// Added to the product.
    pub offset: f64,
    /// Whether the model enforces it as a coupling.
    pub coupled: bool,
}

/// A visual shape of URDF's `<geometry>`, in its own frame (boxes, cylinders and spheres centred
/// on its origin, a cylinder's axis along its Z) \[m\].
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Edges along x, y, z.
    Box([f64; 3]),
    /// Radius and length.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along Z.
        length: f64,
    },
    /// Radius.
    Sphere(f64),
    /// A mesh file: the URDF's `filename` resolved to a path when found (else as written), and
    /// its scale per axis.
    Mesh {
        /// `file://…` of the resolved file, or the URDF's `filename` (`package://…`).
        url: String,
        /// Scale per axis.
        scale: [f64; 3],
    },
}

/// A visual fixed to a body: a URDF link's `<visual>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// Index of the body.
    pub body: usize,
    /// The shape's frame in the body's frame, `q_{v/o_b}`.
    pub pose: DualQuaternion,
    /// The shape.
    pub shape: Shape,
    /// `[r, g, b, a]` in 0..1, if the URDF gives a colour.
    pub color: Option<[f64; 4]>,
}
