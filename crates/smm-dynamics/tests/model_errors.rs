//! Every refusal of `ModelBuilder::build` is an error value that names the body or joint at
//! fault, and a valid model reports the topology of (2.33)–(2.34).

use dq::Quaternion;
use nalgebra::{Matrix3, Vector3};
use smm_dynamics::{Body, JointSpec, JointType, ModelBuilder, ModelError};

fn body(name: &str) -> Body {
    Body {
        name: name.into(),
        mass: 1.0,
        inertia: Matrix3::identity() * 0.1,
    }
}

fn joint(name: &str, parent: &str, child: &str) -> JointSpec {
    JointSpec {
        name: name.into(),
        kind: JointType::Revolute,
        parent: parent.into(),
        child: child.into(),
        q_joint_parent: Quaternion::IDENTITY,
        r_joint_parent: Vector3::new(0.1, 0.0, 0.0),
        q_child_joint: Quaternion::IDENTITY,
        r_child_joint: Vector3::new(0.1, 0.0, 0.0),
    }
}

fn build(bodies: Vec<Body>, joints: Vec<JointSpec>) -> Result<smm_dynamics::Model, ModelError> {
    let mut b = ModelBuilder::new();
    bodies.into_iter().for_each(|x| {
        b.body(x);
    });
    joints.into_iter().for_each(|x| {
        b.joint(x);
    });
    b.build()
}

fn refused(bodies: Vec<Body>, joints: Vec<JointSpec>, names: &[&str]) -> ModelError {
    let err = build(bodies, joints).expect_err("model should be refused");
    let text = err.to_string();
    for name in names {
        assert!(
            text.contains(&format!("`{name}`")),
            "message `{text}` does not name `{name}`"
        );
    }
    err
}

#[test]
fn each_defect_is_refused_by_name() {
    let chain = || vec![body("base"), body("arm")];
    let hinge = || vec![joint("hinge", "base", "arm")];
    assert!(build(chain(), hinge()).is_ok());

    assert_eq!(build(vec![], vec![]).unwrap_err(), ModelError::NoBodies);
    refused(vec![body("base"), body("base")], vec![], &["base"]);
    refused(
        chain(),
        vec![joint("hinge", "base", "arm"), joint("hinge", "base", "arm")],
        &["hinge"],
    );

    for mass in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut b = chain();
        b[1].mass = mass;
        assert!(matches!(
            refused(b, hinge(), &["arm"]),
            ModelError::NonPositiveMass { .. }
        ));
    }
    let mut b = chain();
    b[1].inertia[(0, 1)] = 0.05;
    assert!(matches!(
        refused(b, hinge(), &["arm"]),
        ModelError::InertiaNotSymmetric { .. }
    ));
    let mut b = chain();
    b[1].inertia[(2, 2)] = -0.1;
    assert!(matches!(
        refused(b, hinge(), &["arm"]),
        ModelError::InertiaNotPositiveDefinite { .. }
    ));
    let mut b = chain();
    b[0].inertia[(1, 1)] = f64::NAN;
    assert!(matches!(
        refused(b, hinge(), &["base"]),
        ModelError::NonFiniteBody { .. }
    ));

    let mut j = hinge();
    j[0].q_joint_parent = Quaternion::new(1.0, 0.1, 0.0, 0.0);
    assert!(matches!(
        refused(chain(), j, &["hinge"]),
        ModelError::NonUnitQuaternion { .. }
    ));
    let mut j = hinge();
    j[0].r_child_joint.y = f64::INFINITY;
    assert!(matches!(
        refused(chain(), j, &["hinge"]),
        ModelError::NonFiniteJoint { .. }
    ));

    refused(
        chain(),
        vec![joint("hinge", "base", "hand")],
        &["hinge", "hand"],
    );
    let three = || vec![body("base"), body("a"), body("b")];
    let err = refused(
        three(),
        vec![joint("j1", "base", "a"), joint("j2", "b", "a")],
        &["a", "j1", "j2"],
    );
    assert!(matches!(err, ModelError::TwoParents { .. }));
    let err = refused(three(), vec![joint("j1", "base", "a")], &["base", "b"]);
    assert!(matches!(err, ModelError::TwoRoots { .. }));
    // A loop closed through the base leaves no root.
    let err = refused(
        chain(),
        vec![joint("j1", "base", "arm"), joint("j2", "arm", "base")],
        &[],
    );
    assert!(matches!(err, ModelError::NoRoot { .. }));
    // A loop away from the base is cut off from it.
    let err = refused(
        three(),
        vec![joint("j1", "a", "b"), joint("j2", "b", "a")],
        &[],
    );
    assert!(matches!(err, ModelError::Cycle { .. }));
    assert!(matches!(
        refused(chain(), vec![joint("self", "arm", "arm")], &["arm"]),
        ModelError::Cycle { .. }
    ));
}

#[test]
fn topology_of_a_two_branch_tree() {
    // base → a → b and base → c: two branches, ended by b and c.
    let bodies = vec![body("base"), body("a"), body("b"), body("c")];
    let mut joints = vec![
        joint("ja", "base", "a"),
        joint("jb", "a", "b"),
        joint("jc", "base", "c"),
    ];
    joints[2].kind = JointType::Spherical;
    let model = build(bodies, joints).unwrap();
    assert_eq!(
        (
            model.n_bodies(),
            model.n_joints(),
            model.dof(),
            model.n_reactions()
        ),
        (4, 3, 5, 13)
    );
    assert_eq!(model.n_branches(), 2);
    let c = model.incidence();
    for (i, j) in model.joints().iter().enumerate() {
        assert_eq!(c.row(i).iter().filter(|&&x| x != 0.0).count(), 2);
        assert_eq!((c[(i, j.parent)], c[(i, j.child)]), (-1.0, 1.0));
    }
    let t = model.branch_termination();
    let leaves: Vec<&str> = (0..4)
        .filter(|&b| t[b] == 1.0)
        .map(|b| model.bodies()[b].name.as_str())
        .collect();
    assert_eq!(leaves, ["b", "c"]);
    // Depth-first order: a's subtree before c.
    let order: Vec<&str> = model.bodies().iter().map(|b| b.name.as_str()).collect();
    assert_eq!(order, ["base", "a", "b", "c"]);
    assert_eq!(model.joints()[2].gamma_offset, 2);
}

/// Physical nonsense is refused: masses, inertias and offsets beyond the documented bounds
/// (`MAX_MASS`, `MAX_INERTIA`, `MAX_LENGTH`), and principal moments that break the triangle
/// inequality; a flat plate (at equality) and the bounds themselves are accepted.
#[test]
fn physical_bounds_and_the_triangle_inequality() {
    use smm_dynamics::{MAX_INERTIA, MAX_LENGTH, MAX_MASS};
    let chain = || vec![body("base"), body("arm")];
    let hinge = || vec![joint("hinge", "base", "arm")];

    // Two bodies of 1e308 kg: each finite, their total not.
    let mut b = chain();
    b[0].mass = 1e308;
    b[1].mass = 1e308;
    assert!(matches!(
        refused(b, hinge(), &["base"]),
        ModelError::MassTooLarge { .. }
    ));
    let mut b = chain();
    b[0].mass = MAX_MASS;
    b[0].inertia = Matrix3::identity() * MAX_INERTIA;
    let model = build(b, hinge()).unwrap();
    assert!(model.total_mass().is_finite());
    let mut b = chain();
    b[1].inertia = Matrix3::identity() * (2.0 * MAX_INERTIA);
    assert!(matches!(
        refused(b, hinge(), &["arm"]),
        ModelError::InertiaTooLarge { .. }
    ));

    // I_zz > I_xx + I_yy: positive definite, yet no rigid body has it.
    let mut b = chain();
    b[1].inertia = Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.3));
    let err = refused(b, hinge(), &["arm"]);
    assert!(
        matches!(err, ModelError::InertiaNotPhysical { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("triangle inequality"), "{err}");
    // The same, rotated about x by 30°: the test is on the principal moments.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let rot = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
    let mut b = chain();
    b[1].inertia = rot * Matrix3::from_diagonal(&Vector3::new(0.3, 0.1, 0.1)) * rot.transpose();
    assert!(matches!(
        refused(b, hinge(), &["arm"]),
        ModelError::InertiaNotPhysical { .. }
    ));
    // A flat plate, I_zz = I_xx + I_yy, rotated (rounding on both sides of equality): accepted.
    let mut b = chain();
    b[1].inertia = rot * Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3)) * rot.transpose();
    assert!(build(b, hinge()).is_ok());

    // Offsets of 1e308 m, and just beyond the bound.
    for length in [1e308, 1.5 * MAX_LENGTH] {
        let mut j = hinge();
        j[0].r_joint_parent = Vector3::new(length, 0.0, 0.0);
        assert!(matches!(
            refused(chain(), j, &["hinge"]),
            ModelError::OffsetTooLong { .. }
        ));
    }
    let mut j = hinge();
    j[0].r_child_joint = Vector3::new(0.0, 0.0, MAX_LENGTH);
    assert!(build(chain(), j).is_ok());
}
