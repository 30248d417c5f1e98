//! Each way a URDF can be refused, with the element (and its line and column) named; a missing
//! mesh only warns. The cases are files of `tests/urdfs/` (`bad/`, `warn/`), broken copies of
//! `two_link.urdf`, so that the fuzzer (`tests/fuzz_inputs.rs`) starts from them too. `tests/python/test_urdf_pinocchio.py` checks the URDFs that load.

use std::path::Path;

use smm::model_file::{PackagePath, parse_urdf};

/// A fixture of `tests/urdfs/`: `two_link.urdf` (a base, a revolute `hinge` about Y carrying
/// `arm`, a fixed `tcp_joint` to the massless `tcp`) or one of its broken copies, `bad/<case>`
/// (refused) and `warn/<case>` (loaded with a warning). `tests/fuzz_inputs.rs` starts from the
/// same files.
fn fixture(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/urdfs")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The refusal of `bad/<case>.urdf`, with its text.
fn refused_case(case: &str) -> (String, String) {
    let text = fixture(&format!("bad/{case}.urdf"));
    (refused(&text), text)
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

/// Every file of `bad/` is refused at a place in it, so none is left without its refusal.
#[test]
fn every_bad_fixture_is_refused_at_a_place() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdfs/bad");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let (e, _) = refused_case(name.trim_end_matches(".urdf"));
        assert!(e.starts_with("r.urdf:"), "{name}: {e}");
        count += 1;
    }
    assert_eq!(count, 17);
}

#[test]
fn the_base_robot_loads() {
    let file = parse(&fixture("two_link.urdf")).unwrap();
    assert_eq!(file.model.dof(), 1);
    assert!(file.warnings.is_empty(), "{:?}", file.warnings);
}

#[test]
fn malformed_xml_is_refused_at_its_line() {
    let (e, text) = refused_case("malformed_xml");
    assert!(e.starts_with("r.urdf:"), "{e}");
    assert!(e.contains("not well-formed XML"), "{e}");
    let line: usize = e.split(':').nth(1).unwrap().parse().unwrap();
    assert!(line >= line_of(&text, "<link name=\"tcp\"/>"), "{e}");
}

#[test]
fn a_root_element_other_than_robot_is_refused() {
    let (e, _) = refused_case("root_not_robot");
    assert_eq!(
        e,
        "r.urdf:1:1: the root element is <model>; a URDF's is <robot>"
    );
}

#[test]
fn a_joint_naming_a_missing_link_is_refused_at_that_element() {
    let (e, text) = refused_case("missing_child_link");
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
    // base -> arm -> tcp, and a joint `loop` tcp -> base closes the loop: base gets a parent.
    let (e, _) = refused_case("cycle");
    assert!(
        e.starts_with("r.urdf:1:1") || e.starts_with("r.urdf:"),
        "{e}"
    );
    assert!(e.contains("no root link") && e.contains("cycle"), "{e}");
}

#[test]
fn a_link_with_two_parents_is_refused() {
    // A joint `second` from base to tcp, which `tcp_joint` already moves.
    let (e, text) = refused_case("two_parents");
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
    let (e, text) = refused_case("two_roots");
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
    let (e, text) = refused_case("unknown_joint_type");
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
        let (e, text) = refused_case(&format!("{kind}_joint"));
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
    let (e, text) = refused_case("inertia_not_psd");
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
    let (e, text) = refused_case("non_physical_inertia");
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
    let (e, text) = refused_case("negative_mass");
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
    let (e, text) = refused_case("zero_mass_leaf");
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
    let (e, text) = refused_case("massless_link_between_moving_joints");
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
    let (e, _) = refused_case("massless_root");
    assert!(
        e.starts_with("r.urdf:3:3: the root link `base` (the free-flying base)"),
        "{e}"
    );
}

#[test]
fn inverted_limits_are_refused_at_the_limit() {
    let (e, text) = refused_case("inverted_limits");
    let line = line_of(&text, "<limit");
    assert_eq!(
        e,
        format!("r.urdf:{line}:5: joint `hinge`: inverted limits, lower 1 > upper -1")
    );
}

#[test]
fn a_bad_number_is_refused_at_its_element() {
    let (e, text) = refused_case("bad_number");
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
    let file = parse(&fixture("warn/missing_mesh.urdf")).unwrap();
    assert_eq!(file.warnings.len(), 1, "{:?}", file.warnings);
    assert!(
        file.warnings[0].contains("1 mesh file(s) not found, e.g. `package://nowhere/tool.stl`")
    );
    assert!(file.warnings[0].contains("never for dynamics"));
}

#[test]
fn a_missing_axis_warns_and_takes_the_urdf_default() {
    let file = parse(&fixture("warn/missing_axis.urdf")).unwrap();
    assert_eq!(file.warnings.len(), 1, "{:?}", file.warnings);
    assert!(file.warnings[0].contains("joint `hinge` has no <axis>: the URDF default (1, 0, 0)"));
}
