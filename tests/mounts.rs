//! `[[mount]]`: URDFs fixed to bodies of a model file. The rebuilt two-arm spacecraft is the
//! same robot as `models/two_arm_spacecraft.toml`; a mount on a body with a parent joint moves
//! that body's frame to the lumped CoM and keeps the geometry, as the same robot written as one
//! URDF (the mount a fixed joint) shows; refusals are located.

mod twins;

use std::path::{Path, PathBuf};

use smm::model_file::{PackagePath, load_model, parse_model, parse_urdf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Body `i` of `a` is body `map[i]` of `b`, matched by name.
fn by_name(a: &smm_dynamics::Model, b: &smm_dynamics::Model) -> Vec<usize> {
    a.bodies()
        .iter()
        .map(|body| b.body_index(&body.name).expect("the same bodies"))
        .collect()
}

#[test]
fn the_mounted_two_arm_spacecraft_is_the_hand_written_one() {
    let hand = load_model(&root().join("models/two_arm_spacecraft.toml")).unwrap();
    let mounted = load_model(&root().join("models/two_arm_spacecraft_mounted.toml")).unwrap();
    let names = |m: &smm_dynamics::Model| -> Vec<String> {
        m.joints().iter().map(|j| j.name.clone()).collect()
    };
    assert_eq!(names(&hand.model), names(&mounted.model));
    assert_eq!(hand.model.total_mass(), mounted.model.total_mass());
    let map = by_name(&mounted.model, &hand.model);
    assert_eq!(map, (0..13).collect::<Vec<_>>());
    let worst = twins::worst_difference(&mounted.model, &hand.model, &map, 200, 3);
    println!("two_arm_spacecraft_mounted vs two_arm_spacecraft: {worst:.1e}");
    assert!(worst < 1e-12, "{worst:e}");
    // Each arm's tool frame, prefixed, on its wrist 3; the limits came along.
    for arm in ["arm_a_", "arm_b_"] {
        let tool = mounted.frame(&format!("{arm}tool0")).unwrap();
        assert_eq!(
            mounted.model.bodies()[tool.body].name,
            format!("{arm}wrist_3")
        );
    }
    let pan = mounted.model.joint_index("arm_b_shoulder_pan").unwrap();
    assert_eq!(mounted.joint_limits[pan].effort, Some(150.0));
}

/// The Panda mounted on `bus`, itself on a revolute joint below a `sat`: as a model TOML with
/// `[[mount]]`, and as one URDF where the mount is a fixed joint.
#[test]
fn a_mount_merges_the_root_into_its_host_as_a_fixed_joint_would() {
    let panda =
        std::fs::read_to_string(root().join("models/example-robot-data/panda.urdf")).unwrap();
    let (xyz, rpy) = ("0.1 -0.2 0.3", "0 0 1.5707963267948966");
    let host = r#"
  <link name="sat">
    <inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="12" iyz="0" izz="14"/></inertial>
  </link>
  <link name="bus">
    <inertial><origin xyz="0.05 0 0"/><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="slew" type="revolute">
    <parent link="sat"/><child link="bus"/>
    <origin xyz="0 0 1"/><axis xyz="0 0 1"/>
  </joint>
"#;
    let fixed = format!(
        r#"  <joint name="mount" type="fixed">
    <parent link="bus"/><child link="panda_link0"/><origin xyz="{xyz}" rpy="{rpy}"/>
  </joint>
"#
    );
    let start = panda.find("<link name=\"panda_link0\">").unwrap();
    let one_urdf = format!("{}{host}{fixed}{}", &panda[..start], &panda[start..]);
    let whole = parse_urdf(
        &one_urdf,
        "one.urdf",
        Path::new("."),
        &PackagePath::default(),
    )
    .unwrap();

    let toml = r#"name = "panda_on_bus"
[[body]]
name = "sat"
mass = 100.0
inertia = [[10, 0, 0], [0, 12, 0], [0, 0, 14]]
[[body]]
name = "bus"
mass = 5.0
inertia = [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
[[joint]]
name = "slew"
type = "R"
parent = "sat"
child = "bus"
q_joint_parent = [1, 0, 0, 0]
r_joint_parent = [0, 0, 1]
r_child_joint = [0.05, 0, 0]
[[mount]]
urdf = "example-robot-data/panda.urdf"
body = "bus"
q_root_body = [0.7071067811865476, 0, 0, 0.7071067811865476]
r_root_body = [0.05, -0.2, 0.3]    # 0.1 - 0.05: from the bus's own CoM
"#;
    let origin = root().join("models/panda_on_bus.toml");
    let mounted = parse_model(toml, origin.to_str().unwrap()).unwrap();
    let names = |m: &smm_dynamics::Model| -> Vec<String> {
        m.joints().iter().map(|j| j.name.clone()).collect()
    };
    assert_eq!(names(&mounted.model), names(&whole.model));
    let map = by_name(&mounted.model, &whole.model);
    let worst = twins::worst_difference(&mounted.model, &whole.model, &map, 200, 4);
    println!("Panda mounted vs one URDF: {worst:.1e}");
    assert!(worst < 1e-12, "{worst:e}");
    // The Panda's link frames are kept, on the bus for its root.
    let link0 = mounted.frame("panda_link0").unwrap();
    assert_eq!(mounted.model.bodies()[link0.body].name, "bus");
    assert!(mounted.frame("panda_hand_tcp").is_some());
}

#[test]
fn mount_refusals_are_located() {
    let base = r#"name = "m"
[[body]]
name = "bus"
mass = 5.0
inertia = [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
[[mount]]
urdf = "ur5_like_arm.urdf"
body = "bus"
"#;
    let origin = root().join("models/m.toml");
    let origin = origin.to_str().unwrap();
    let refused = |text: &str| parse_model(text, origin).unwrap_err().to_string();
    let e = refused(&base.replace("body = \"bus\"\n", "body = \"hull\"\n"));
    assert!(
        e.starts_with(&format!(
            "{origin}:8:8: mount of `ur5_like_arm.urdf`: no body `hull`"
        )),
        "{e}"
    );
    let e = refused(&base.replace("ur5_like_arm.urdf", "nowhere.urdf"));
    assert!(
        e.starts_with(&format!(
            "{origin}:7:8: mount: cannot read the URDF `nowhere.urdf`"
        )),
        "{e}"
    );
    let e = refused(&format!("{base}q_root_body = [1, 1, 0, 0]\n"));
    assert!(
        e.contains(":9:15: mount of `ur5_like_arm.urdf`: `q_root_body` is not a unit"),
        "{e}"
    );
    // Mounted twice with one prefix: the names collide.
    let twice = format!("{base}[[mount]]\nurdf = \"ur5_like_arm.urdf\"\nbody = \"bus\"\n");
    let e = refused(&twice);
    assert!(
        e.contains("becomes body `shoulder`, which the model already has"),
        "{e}"
    );
    // A massless root is fine mounted, refused alone.
    assert!(parse_model(base, origin).is_ok());
    let alone = load_model(&root().join("models/ur5_like_arm.urdf"))
        .unwrap_err()
        .to_string();
    assert!(
        alone.contains("the root link `mount` (the free-flying base)"),
        "{alone}"
    );
}

#[test]
fn visual_tables_draw_shapes_on_bodies_and_refuse_bad_ones() {
    let base = r#"name = "v"
[[body]]
name = "bus"
mass = 5.0
inertia = [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
[[visual]]
body = "bus"
shape = "box"
size = [1, 2, 3]
r_visual_body = [0, 0, 0.5]
color = [0.5, 0.5, 0.5, 1]
"#;
    let file = parse_model(base, "v.toml").unwrap();
    assert_eq!(file.visuals.len(), 1);
    let v = &file.visuals[0];
    assert_eq!(v.shape, smm::model_file::Shape::Box([1.0, 2.0, 3.0]));
    assert_eq!(
        v.pose.translation_reference(),
        nalgebra::Vector3::new(0.0, 0.0, 0.5)
    );
    assert_eq!(v.color, Some([0.5, 0.5, 0.5, 1.0]));
    let refused = |text: String| parse_model(&text, "v.toml").unwrap_err().to_string();
    let e = refused(base.replace("body = \"bus\"\nshape", "body = \"hull\"\nshape"));
    assert_eq!(e, "v.toml:7:8: visual: no body `hull`");
    let e = refused(base.replace("shape = \"box\"", "shape = \"cone\""));
    assert!(
        e.starts_with("v.toml:8:9: visual on `bus`: unknown shape `cone`"),
        "{e}"
    );
    let e = refused(base.replace("size = [1, 2, 3]", "size = [1, 2, 3]\nradius = 1.0"));
    assert!(
        e.starts_with("v.toml:10:10: visual on `bus`: `radius` is not a key of a box"),
        "{e}"
    );
    let e = refused(base.replace("size = [1, 2, 3]", "size = [1, 0, 3]"));
    assert!(
        e.starts_with("v.toml:9:8: visual on `bus`: `size` must be positive"),
        "{e}"
    );
    let e = refused(base.replace("color = [0.5, 0.5, 0.5, 1]", "color = [2, 0, 0, 1]"));
    assert!(
        e.starts_with("v.toml:11:9: visual on `bus`: `color` entries must lie in 0..1"),
        "{e}"
    );
}
