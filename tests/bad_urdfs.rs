//! Each way a URDF can be refused, with the element (and its line and column) named; a missing
//! mesh only warns. `tests/python/test_urdf_pinocchio.py` checks the URDFs that load.

use std::path::Path;

use smm::model_file::{PackagePath, parse_urdf};

/// A two-link arm on a base: `base` -(revolute `hinge`, axis y)-> `arm` -(fixed `tcp_joint`)->
/// `tcp`. `{extra}` is spliced before `</robot>`.
fn robot(extra: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <inertial>
      <mass value="10"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0.1 0.2 0.3"/>
      <mass value="1"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="tcp"/>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="2" effort="30"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="arm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.6"/>
  </joint>
{extra}</robot>
"#
    )
}

fn parse(text: &str) -> Result<smm::model_file::ModelFile, String> {
    parse_urdf(text, "r.urdf", Path::new("."), &PackagePath::default()).map_err(|e| e.to_string())
}

/// The error of `text`, which must be refused.
fn refused(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// The line (1-based) of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not in the text"));
    text[..at].lines().count() + usize::from(text[..at].ends_with('\n'))
}

#[test]
fn the_base_robot_loads() {
    let file = parse(&robot("")).unwrap();
    assert_eq!(file.model.dof(), 1);
    assert!(file.warnings.is_empty(), "{:?}", file.warnings);
}

#[test]
fn malformed_xml_is_refused_at_its_line() {
    let text = robot("").replace(
        "</link>\n  <link name=\"tcp\"/>",
        "\n  <link name=\"tcp\"/>",
    );
    let e = refused(&text);
    assert!(e.starts_with("r.urdf:"), "{e}");
    assert!(e.contains("not well-formed XML"), "{e}");
    let line: usize = e.split(':').nth(1).unwrap().parse().unwrap();
    assert!(line >= line_of(&text, "<link name=\"tcp\"/>"), "{e}");
}

#[test]
fn a_root_element_other_than_robot_is_refused() {
    let e = refused("<model name=\"x\"/>");
    assert_eq!(
        e,
        "r.urdf:1:1: the root element is <model>; a URDF's is <robot>"
    );
}

#[test]
fn a_joint_naming_a_missing_link_is_refused_at_that_element() {
    let text = robot("").replace("<child link=\"tcp\"/>", "<child link=\"tool\"/>");
    let e = refused(&text);
    let line = line_of(&text, "<child link=\"tool\"/>");
    assert_eq!(
        e,
        format!(
            "r.urdf:{line}:5: joint `tcp_joint`: its child link `tool` is not defined (no <link \
             name=\"tool\">)"
        )
    );
}

#[test]
fn a_cycle_is_refused() {
    // base -> arm -> tcp, and tcp -> base closes the loop: base gets a parent.
    let extra = r#"  <joint name="loop" type="fixed">
    <parent link="tcp"/>
    <child link="base"/>
  </joint>
"#;
    let text = robot(extra);
    let e = refused(&text);
    assert!(
        e.starts_with("r.urdf:1:1") || e.starts_with("r.urdf:"),
        "{e}"
    );
    assert!(e.contains("no root link") && e.contains("cycle"), "{e}");
}

#[test]
fn a_link_with_two_parents_is_refused() {
    let extra = r#"  <joint name="second" type="fixed">
    <parent link="base"/>
    <child link="tcp"/>
  </joint>
"#;
    let text = robot(extra);
    let e = refused(&text);
    let line = line_of(&text, "<joint name=\"second\"") + 2;
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:5: link `tcp` is the child of two joints, `tcp_joint` and `second`"
        )),
        "{e}"
    );
}

#[test]
fn two_roots_are_refused_at_the_second() {
    let extra = "  <link name=\"loose\"/>\n";
    let text = robot(extra);
    let e = refused(&text);
    let line = line_of(&text, "<link name=\"loose\"/>");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:3: two root links, `base` and `loose`"
        )),
        "{e}"
    );
}

#[test]
fn an_unknown_joint_type_is_refused() {
    let text = robot("").replace("type=\"fixed\"", "type=\"welded\"");
    let e = refused(&text);
    let line = line_of(&text, "type=\"welded\"");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:3: joint `tcp_joint`: unknown joint type `welded`"
        )),
        "{e}"
    );
}

#[test]
fn floating_and_planar_joints_are_refused_with_the_reason() {
    for kind in ["floating", "planar"] {
        let text = robot("").replace("type=\"revolute\"", &format!("type=\"{kind}\""));
        let e = refused(&text);
        let line = line_of(&text, "<joint name=\"hinge\"");
        assert!(
            e.starts_with(&format!(
                "r.urdf:{line}:3: joint `hinge`: a {kind} joint has no counterpart"
            )),
            "{e}"
        );
    }
}

#[test]
fn an_inertia_not_positive_semi_definite_is_refused_at_its_element() {
    let text = robot("").replace("ixx=\"1\" ixy=\"0\"", "ixx=\"1\" ixy=\"3\"");
    let e = refused(&text);
    let line = line_of(&text, "ixy=\"3\"");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:7: link `base`: the inertia is not positive semi-definite"
        )),
        "{e}"
    );
}

#[test]
fn a_non_physical_inertia_is_refused_at_its_element() {
    // Principal moments 0.02, 0.02, 0.05: the largest exceeds the sum of the others.
    let text = robot("").replace("izz=\"0.001\"", "izz=\"0.05\"");
    let e = refused(&text);
    let line = line_of(&text, "izz=\"0.05\"");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:7: link `arm`: the principal moments"
        )),
        "{e}"
    );
    assert!(e.contains("triangle inequality"), "{e}");
}

#[test]
fn a_negative_mass_is_refused() {
    let text = robot("").replace("<mass value=\"1\"/>", "<mass value=\"-1\"/>");
    let e = refused(&text);
    let line = line_of(&text, "value=\"-1\"");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:7: link `arm`: mass -1 kg is negative"
        )),
        "{e}"
    );
}

#[test]
fn a_zero_mass_leaf_is_refused() {
    // A finger on a prismatic joint with no <inertial>.
    let extra = r#"  <link name="finger"/>
  <joint name="slide" type="prismatic">
    <parent link="arm"/>
    <child link="finger"/>
    <axis xyz="1 0 0"/>
  </joint>
"#;
    let text = robot(extra);
    let e = refused(&text);
    let line = line_of(&text, "<link name=\"finger\"/>");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:3: zero-mass leaf: link `finger` ends a branch at the prismatic joint `slide`"
        )),
        "{e}"
    );
}

#[test]
fn a_massless_link_between_moving_joints_is_refused() {
    // `tcp` becomes a massless link on a revolute joint, carrying a massive one.
    let extra = r#"  <link name="tip">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="roll" type="continuous">
    <parent link="tcp"/>
    <child link="tip"/>
  </joint>
"#;
    let text = robot(extra).replace(
        "<joint name=\"tcp_joint\" type=\"fixed\">",
        "<joint name=\"tcp_joint\" type=\"revolute\">",
    );
    let e = refused(&text);
    let line = line_of(&text, "<link name=\"tcp\"/>");
    assert!(
        e.starts_with(&format!(
            "r.urdf:{line}:3: link `tcp` is moved by the revolute joint `tcp_joint` but has no mass"
        )),
        "{e}"
    );
}

#[test]
fn a_massless_root_is_refused() {
    let text = robot("")
        .replace("<mass value=\"10\"/>", "<mass value=\"0\"/>")
        .replace(
            "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"",
            "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"",
        );
    let e = refused(&text);
    assert!(
        e.starts_with("r.urdf:3:3: the root link `base` (the free-flying base)"),
        "{e}"
    );
}

#[test]
fn inverted_limits_are_refused_at_the_limit() {
    let text = robot("").replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"");
    let e = refused(&text);
    let line = line_of(&text, "<limit");
    assert_eq!(
        e,
        format!("r.urdf:{line}:5: joint `hinge`: inverted limits, lower 1 > upper -1")
    );
}

#[test]
fn a_bad_number_is_refused_at_its_element() {
    let text = robot("").replace("<origin xyz=\"0 0 0.5\"/>", "<origin xyz=\"0 0 half\"/>");
    let e = refused(&text);
    let line = line_of(&text, "half");
    assert_eq!(
        e,
        format!(
            "r.urdf:{line}:5: joint `hinge`: <origin xyz=\"0 0 half\"> must be 3 finite number(s)"
        )
    );
}

#[test]
fn a_missing_mesh_only_warns() {
    let text = robot("").replace(
        "<link name=\"tcp\"/>",
        "<link name=\"tcp\"><visual><geometry><mesh filename=\"package://nowhere/tool.stl\"/></geometry></visual></link>",
    );
    let file = parse(&text).unwrap();
    assert_eq!(file.warnings.len(), 1, "{:?}", file.warnings);
    assert!(
        file.warnings[0].contains("1 mesh file(s) not found, e.g. `package://nowhere/tool.stl`")
    );
    assert!(file.warnings[0].contains("never for dynamics"));
}

#[test]
fn a_missing_axis_warns_and_takes_the_urdf_default() {
    let text = robot("").replace("<axis xyz=\"0 1 0\"/>", "");
    let file = parse(&text).unwrap();
    assert_eq!(file.warnings.len(), 1, "{:?}", file.warnings);
    assert!(file.warnings[0].contains("joint `hinge` has no <axis>: the URDF default (1, 0, 0)"));
}
