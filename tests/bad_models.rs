//! Model files that must be refused: each error names the body or joint at fault and points
//! at `file:line:column` of the offending key or table.

use smm::model_file::{ModelFileError, load_model, parse_model};

/// A valid two-body file in body axes; the cases below break it one way each.
const GOOD: &str = r#"name = "bad"

[[body]]
name = "base"
mass = 100.0
inertia = [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 10.0]]

[[body]]
name = "link"
mass = 1.0
inertia = [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]

[[joint]]
name = "hinge"
type = "R"
parent = "base"
child = "link"
q_joint_parent = [1, 0, 0, 0]
r_joint_parent = [0, 0, 0.5]
r_child_joint = [0.25, 0, 0]
"#;

/// The same model with its offsets measured in the inertial frame at a reference configuration.
const GOOD_INERTIAL: &str = r#"name = "bad"

[reference]

[[body]]
name = "base"
mass = 100.0
inertia = [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 10.0]]

[[body]]
name = "link"
mass = 1.0
inertia = [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]

[[joint]]
name = "hinge"
type = "R"
parent = "base"
child = "link"
q_joint_parent = [1, 0, 0, 0]
r_joint_parent_inertial = [0, 0, 0.5]
r_child_joint_inertial = [0, 0.25, 0]
reference_deg = 90
"#;

/// `text` with the one occurrence of `from` replaced by `to`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` is not unique");
    text.replace(from, to)
}

/// The line (from 1) of the last occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("no `{needle}`"));
    text[..at].matches('\n').count() + 1
}

/// Asserts that `text` is refused at the line of (the last) `at`, with a message naming each
/// of `names`; returns the message.
fn refused(text: &str, at: &str, names: &[&str]) -> String {
    let message = match parse_model(text, "bad.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    };
    eprintln!("{message}");
    let line = line_of(text, at);
    assert!(
        message.starts_with(&format!("bad.toml:{line}:")),
        "expected line {line}: {message}"
    );
    for name in names {
        assert!(message.contains(name), "`{name}` not in: {message}");
    }
    message
}

#[test]
fn the_good_files_load() {
    for text in [GOOD, GOOD_INERTIAL] {
        let file = parse_model(text, "good.toml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(file.model.dof(), 1);
    }
}

#[test]
fn toml_syntax_error() {
    refused(&edit(GOOD, "[[joint]]", "[[joint]"), "[[joint]", &[]);
}

#[test]
fn unknown_key() {
    let text = edit(GOOD, "mass = 1.0\n", "mass = 1.0\ncolour = \"red\"\n");
    refused(&text, "colour", &["body `link`", "colour"]);
}

#[test]
fn wrong_type_with_exact_column() {
    let text = edit(GOOD, "mass = 1.0", "mass = \"heavy\"");
    let message = refused(&text, "heavy", &["body `link`"]);
    assert!(message.starts_with("bad.toml:10:8:"), "{message}");
}

#[test]
fn unknown_joint_type() {
    let text = edit(GOOD, "type = \"R\"", "type = \"Q\"");
    refused(&text, "type = \"Q\"", &["joint `hinge`", "`Q`"]);
}

#[test]
fn missing_key() {
    let text = edit(GOOD, "parent = \"base\"\n", "");
    refused(&text, "[[joint]]", &["joint `hinge`", "parent"]);
}

#[test]
fn non_positive_mass() {
    for mass in ["0.0", "-1.0", "nan"] {
        let text = edit(GOOD, "mass = 1.0", &format!("mass = {mass}"));
        refused(&text, &format!("mass = {mass}"), &["body `link`", "mass"]);
    }
}

#[test]
fn non_symmetric_inertia() {
    let text = edit(
        GOOD,
        "[[0.01, 0, 0], [0, 0.01",
        "[[0.01, 0.002, 0], [0, 0.01",
    );
    refused(&text, "0.002", &["body `link`", "symmetric"]);
}

#[test]
fn non_positive_definite_inertia() {
    let text = edit(GOOD, "[0, 0, 0.001]", "[0, 0, -0.001]");
    refused(&text, "-0.001", &["body `link`", "positive definite"]);
}

#[test]
fn non_unit_quaternion() {
    // Table 5.2's printed digits are not enough: |[0.7071, 0, 0.7071, 0]| = 0.99999.
    let text = edit(GOOD, "[1, 0, 0, 0]", "[0.7071, 0, 0.7071, 0]");
    refused(
        &text,
        "0.7071",
        &["joint `hinge`", "q_joint_parent", "unit"],
    );
}

#[test]
fn non_finite_offset() {
    let text = edit(GOOD, "[0.25, 0, 0]", "[inf, 0, 0]");
    refused(&text, "inf", &["joint `hinge`", "r_child_joint"]);
}

#[test]
fn unknown_body() {
    let text = edit(GOOD, "child = \"link\"", "child = \"lnk\"");
    refused(&text, "lnk", &["joint `hinge`", "`lnk`"]);
}

/// A `[[body]]` table.
fn body(name: &str) -> String {
    format!(
        "\n[[body]]\nname = \"{name}\"\nmass = 0.5\n\
         inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]]\n"
    )
}

/// A `[[joint]]` table.
fn joint(name: &str, parent: &str, child: &str) -> String {
    format!(
        "\n[[joint]]\nname = \"{name}\"\ntype = \"S\"\nparent = \"{parent}\"\nchild = \"{child}\"\n\
         q_joint_parent = [1, 0, 0, 0]\nr_joint_parent = [0.25, 0, 0]\nr_child_joint = [0.1, 0, 0]\n"
    )
}

#[test]
fn duplicate_body_and_joint_names() {
    let text = edit(GOOD, "name = \"link\"", "name = \"base\"");
    refused(&text, "name = \"base\"", &["`base`"]);
    let text = format!("{GOOD}{}{}", body("tip"), joint("hinge", "link", "tip"));
    refused(&text, "name = \"hinge\"", &["`hinge`"]);
}

#[test]
fn two_parents() {
    let text = format!("{GOOD}{}{}", body("tip"), joint("ball", "tip", "link"));
    refused(
        &text,
        "child = \"link\"",
        &["body `link`", "`hinge`", "`ball`"],
    );
}

#[test]
fn disconnected_body() {
    let text = format!("{GOOD}{}", body("tip"));
    refused(&text, "name = \"tip\"", &["`tip`", "not connected"]);
}

#[test]
fn cycles() {
    // Every body has a parent: no base.
    let text = format!("{GOOD}{}", joint("back", "link", "base"));
    refused(&text, "child = \"base\"", &["`base`", "cycle"]);
    // A loop of two bodies beside the tree.
    let (a, b) = (body("a"), body("b"));
    let text = format!(
        "{GOOD}{a}{b}{}{}",
        joint("ab", "a", "b"),
        joint("ba", "b", "a")
    );
    refused(&text, "child = \"a\"", &["`a`", "cycle"]);
    // A joint from a body to itself.
    let text = format!("{GOOD}{}{}", body("tip"), joint("ball", "tip", "tip"));
    refused(&text, "child = \"tip\"", &["`tip`", "cycle"]);
}

#[test]
fn both_or_neither_inertia_form() {
    let cad = "inertia_cad = [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]";
    let both = edit(
        GOOD,
        "mass = 1.0\n",
        &format!("mass = 1.0\n{cad}\nq_body_cad = [1, 0, 0, 0]\n"),
    );
    refused(&both, "inertia_cad", &["body `link`", "not both"]);
    let neither = edit(
        GOOD,
        "inertia = [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]\n",
        "",
    );
    refused(&neither, "[[body]]", &["body `link`", "no inertia"]);
    let no_attitude = edit(
        GOOD,
        "inertia = [[0.01, 0, 0]",
        "inertia_cad = [[0.01, 0, 0]",
    );
    refused(&no_attitude, "inertia_cad", &["body `link`", "q_body_cad"]);
    let lone_attitude = edit(
        GOOD,
        "mass = 1.0\n",
        "mass = 1.0\nq_body_cad = [1, 0, 0, 0]\n",
    );
    refused(&lone_attitude, "q_body_cad", &["body `link`", "q_body_cad"]);
    let bad_attitude = edit(
        &no_attitude,
        "mass = 1.0\n",
        "mass = 1.0\nq_body_cad = [1, 0, 0, 1]\n",
    );
    refused(&bad_attitude, "q_body_cad", &["body `link`", "unit"]);
}

#[test]
fn offset_forms_do_not_mix() {
    let inertial_in_body_file = edit(GOOD, "r_child_joint =", "r_child_joint_inertial =");
    refused(
        &inertial_in_body_file,
        "r_child_joint_inertial",
        &["joint `hinge`", "[reference]"],
    );
    let reference_in_body_file = format!("{GOOD}reference = 0.1\n");
    refused(
        &reference_in_body_file,
        "reference",
        &["joint `hinge`", "[reference]"],
    );
    let body_in_inertial_file = edit(GOOD_INERTIAL, "r_child_joint_inertial =", "r_child_joint =");
    refused(
        &body_in_inertial_file,
        "r_child_joint =",
        &["joint `hinge`", "r_child_joint_inertial"],
    );
    let missing = edit(GOOD_INERTIAL, "r_joint_parent_inertial = [0, 0, 0.5]\n", "");
    refused(
        &missing,
        "[[joint]]",
        &["joint `hinge`", "r_joint_parent_inertial"],
    );
}

#[test]
fn reference_coordinates() {
    let missing = edit(GOOD_INERTIAL, "reference_deg = 90\n", "");
    refused(&missing, "[[joint]]", &["joint `hinge`", "reference"]);
    let both = format!("{GOOD_INERTIAL}reference = 1.0\n");
    refused(&both, "reference_deg", &["joint `hinge`", "not both"]);
    let prismatic = edit(GOOD_INERTIAL, "type = \"R\"", "type = \"P\"");
    refused(&prismatic, "reference_deg", &["joint `hinge`", "R and S"]);
    let wrong_length = edit(
        GOOD_INERTIAL,
        "reference_deg = 90",
        "reference_deg = [90, 0]",
    );
    refused(
        &wrong_length,
        "reference_deg",
        &["joint `hinge`", "R joints have 1 coordinate"],
    );
    let not_a_number = edit(
        GOOD_INERTIAL,
        "reference_deg = 90",
        "reference_deg = \"ninety\"",
    );
    refused(&not_a_number, "ninety", &["joint `hinge`", "number"]);
    let bad_base = edit(
        GOOD_INERTIAL,
        "[reference]\n",
        "[reference]\nq_base = [2, 0, 0, 0]\n",
    );
    refused(&bad_base, "q_base", &["[reference]", "q_base", "unit"]);
    let unknown = edit(
        GOOD_INERTIAL,
        "[reference]\n",
        "[reference]\nangles = [0]\n",
    );
    refused(&unknown, "angles", &["[reference]", "angles"]);
}

#[test]
fn unreadable_file() {
    let path = std::path::Path::new("no/such/model.toml");
    match load_model(path) {
        Err(e @ ModelFileError::Read { .. }) => {
            assert!(e.to_string().starts_with("no/such/model.toml: "))
        }
        other => panic!("{other:?}"),
    }
}

/// `line:column` (1-based, columns in characters) of the last `needle` in `text`.
fn line_column(text: &str, needle: &str) -> String {
    let at = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("no `{needle}`"));
    let before = &text[..at];
    let column = before[before.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    format!("{}:{column}", line_of(text, needle))
}

/// Values the TOML reader cannot turn into a number are reported at their own column, in the
/// body they are in, saying what the file has.
#[test]
fn unreadable_numbers_say_what_they_are() {
    for (value, says) in [
        ("1e400", "overflows a 64-bit float"),
        (
            "12345678901234567890123",
            "beyond the 64-bit range, expected a number",
        ),
        (
            "1979-05-27T07:32:00Z",
            "invalid type: a date-time `1979-05-27T07:32:00Z`, expected a number",
        ),
        ("{ kg = 1 }", "invalid type: a table, expected a number"),
    ] {
        let text = edit(GOOD, "mass = 1.0", &format!("mass = {value}"));
        let message = refused(&text, value, &["body `link`", says]);
        let at = format!("bad.toml:{}: ", line_column(&text, value));
        assert!(message.starts_with(&at), "expected {at}: {message}");
    }
}

/// serde reads a struct from an array of its fields; a table written as an array
/// (`[[reference]]`, `body = [[…]]`) is refused instead of read field by field.
#[test]
fn tables_written_as_arrays_are_refused() {
    let text = edit(GOOD_INERTIAL, "[reference]\n", "[[reference]]\n");
    refused(
        &text,
        "[[reference]]",
        &["invalid type: an array, expected a table"],
    );
    let text = edit(
        GOOD_INERTIAL,
        "[reference]\n",
        "reference = [[1.0, 0.0, 0.0, 0.0]]\n",
    );
    refused(
        &text,
        "reference = ",
        &["invalid type: an array, expected a table"],
    );
}

/// `smm check` tells a model from a scenario by its top-level `[[body]]` tables even when a
/// value overflows, and reports the overflow at its location (it used to read the file as a
/// scenario and report ``unknown field `body` ``).
#[test]
fn check_reports_a_model_s_overflow_at_its_location() {
    for value in ["1e400", "12345678901234567890123"] {
        let text = edit(GOOD, "mass = 1.0", &format!("mass = {value}"));
        assert!(smm::model_file::is_model(&text));
        let dir = std::env::temp_dir().join(format!("smm_bad_models_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("overflow.toml");
        std::fs::write(&path, &text).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_smm"))
            .arg("check")
            .arg(&path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        let at = format!(
            "{}:{}: body `link`",
            path.display(),
            line_column(&text, value)
        );
        assert!(stderr.contains(&at), "expected {at}: {stderr}");
        assert!(!stderr.contains("unknown field"), "{stderr}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    let scenario = "name = \"s\"\nmodel = \"m.toml\"\nduration = 1e400\n";
    assert!(!smm::model_file::is_model(scenario));
}

/// Physical nonsense is refused at the key that holds it: masses whose total overflows,
/// offsets of 1e308 m (in either offset form), reference coordinates beyond the length bound,
/// and principal moments that break the triangle inequality.
#[test]
fn physical_nonsense_is_refused_at_its_key() {
    let heavy = edit(GOOD, "mass = 100.0", "mass = 1e308");
    let heavy = edit(&heavy, "mass = 1.0", "mass = 1e308");
    let message = refused(
        &heavy,
        "mass = 1e308\ninertia = [[10.0",
        &["body `base`", "bound"],
    );
    assert!(
        message.contains(&line_column(&heavy, "1e308\ninertia = [[10.0")),
        "{message}"
    );

    let far = edit(
        GOOD,
        "r_joint_parent = [0, 0, 0.5]",
        "r_joint_parent = [0, 0, 1e308]",
    );
    refused(
        &far,
        "r_joint_parent",
        &["joint `hinge`", "r_joint_parent", "bound"],
    );
    let far = edit(
        GOOD_INERTIAL,
        "r_child_joint_inertial = [0, 0.25, 0]",
        "r_child_joint_inertial = [0, 1e308, 0]",
    );
    refused(
        &far,
        "r_child_joint_inertial",
        &["joint `hinge`", "r_child_joint", "bound"],
    );
    let far = edit(GOOD_INERTIAL, "type = \"R\"", "type = \"P\"");
    let far = edit(&far, "reference_deg = 90", "reference = 1e308");
    refused(
        &far,
        "reference = ",
        &["joint `hinge`", "reference", "bound"],
    );

    let triangle = edit(
        GOOD,
        "[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]",
        "[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.03]]",
    );
    refused(
        &triangle,
        "inertia = [[0.01",
        &["body `link`", "triangle inequality"],
    );
    // A flat plate (I_zz = I_xx + I_yy) is a rigid body.
    let plate = edit(
        GOOD,
        "[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]",
        "[[0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.03]]",
    );
    parse_model(&plate, "plate.toml").unwrap_or_else(|e| panic!("{e}"));
}
