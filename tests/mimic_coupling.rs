//! `mimic = "coupled"` on a `[[mount]]`: the Panda's second finger follows the first in the
//! dynamics (`smm_dynamics::coupling`), through the model file, a scenario and a closed-loop
//! run; `"independent"` (the default) keeps Pinocchio's default; bad uses are refused, located.
//! The dynamics themselves are checked against Pinocchio's mimic joints in
//! tests/python/test_mimic_pinocchio.py and against the reduced equations of motion in
//! crates/smm-dynamics/tests/coupling.rs.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use smm::model_file::parse_model;
use smm::run::simulate;
use smm::sample::Sample;
use smm::scenario::parse_scenario;
use smm_control::{Actuator, Linearization};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models")
}

/// The Panda (the URDF at `urdf`) on a bus, its `<mimic>` treated as `mimic` (none: the key
/// left out).
fn panda_at(urdf: &str, mimic: Option<&str>) -> String {
    let key = mimic.map_or(String::new(), |m| format!("mimic = \"{m}\"\n"));
    format!(
        "name = \"panda\"\n[[body]]\nname = \"bus\"\nmass = 300.0\n\
         inertia = [[50, 0, 0], [0, 50, 0], [0, 0, 50]]\n[[mount]]\n\
         urdf = \"{urdf}\"\nbody = \"bus\"\nr_root_body = [0, 0, 0.5]\n\
         lock = {{ panda_joint3 = 0.0 }}\n{key}"
    )
}

/// [`panda_at`] with the bundled URDF, for a file in `models/`.
fn panda(mimic: Option<&str>) -> String {
    panda_at("example-robot-data/panda.urdf", mimic)
}

fn origin() -> String {
    models().join("panda_coupled.toml").display().to_string()
}

#[test]
fn coupled_mimics_are_couplings_and_independent_ones_warnings() {
    let coupled = parse_model(&panda(Some("coupled")), &origin()).unwrap();
    let model = &coupled.model;
    let [c] = model.couplings() else {
        panic!("{:?}", model.couplings())
    };
    let name = |j: usize| model.joints()[j].name.as_str();
    assert_eq!(
        (name(c.follower), name(c.leader), c.multiplier, c.offset),
        ("panda_finger_joint2", "panda_finger_joint1", 1.0, 0.0)
    );
    assert!(coupled.mimics.iter().all(|m| m.coupled));
    assert!(
        !coupled.warnings.iter().any(|w| w.contains("mimics")),
        "{:?}",
        coupled.warnings
    );
    for mimic in [None, Some("independent")] {
        let file = parse_model(&panda(mimic), &origin()).unwrap();
        assert!(file.model.couplings().is_empty());
        assert!(file.mimics.iter().all(|m| !m.coupled) && file.mimics.len() == 1);
        assert!(
            file.warnings
                .iter()
                .any(|w| w.contains("mimics") && w.contains("mimic = \"coupled\"")),
            "{:?}",
            file.warnings
        );
    }
    // An API user actuating both fingers is refused too.
    let [f1, f2] = [c.leader, c.follower].map(|j| Actuator::Joint(model.joints()[j].gamma_offset));
    let e = Linearization::new(model, &[f1, f2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("are both actuated"), "{e}");
    assert!(Linearization::new(model, &[f1]).is_ok());
    let refused = parse_model(&panda(Some("geared")), &origin())
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains(":11:9: mount of `example-robot-data/panda.urdf`: `mimic = \"geared\"`"),
        "{refused}"
    );
}

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smm_mimic_{test}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A tracking scenario on the coupled Panda (its model file written into `dir`), its
/// `[initial]` lines and the joint actuators (`{ joint = … }` items, before the base's six
/// wrench components) given.
fn scenario(dir: &Path, initial: &str, joints: &str) -> String {
    let urdf = models().join("example-robot-data/panda.urdf");
    let model = panda_at(urdf.to_str().unwrap(), Some("coupled"));
    std::fs::write(dir.join("panda_coupled.toml"), model).unwrap();
    format!(
        "name = \"coupled\"\nmodel = \"panda_coupled.toml\"\nduration = 1.0\n[initial]\n{initial}\n\
         [control]\nrate = 1000\ncontroller = \"tracking\"\n[control.tracker]\nbase = \"bus\"\n\
         end_effector = \"panda_hand_tcp\"\nactuators = [{joints}, {{ base = \"all\" }}]\n\
         [control.tracker.allocation]\nmethod = \"pseudoinverse\"\n\
         [control.base_reference]\ntype = \"hold\"\n\
         [control.end_effector_reference]\ntype = \"point_to_point\"\n\
         offset = [0.05, 0.0, 0.0]\nstart = 0.0\nduration = 1.0\n"
    )
}

// Γ: joints 1, 2, 4, 5, 6, 7, finger 1, finger 2.
const READY: &str = "0, -0.785398, -2.356194, 0, 1.570796, 0.785398";
const ARM: &str = "{ joint = \"panda_joint1\" }, { joint = \"panda_joint2\" }, \
                   { joint = \"panda_joint4\" }, { joint = \"panda_joint5\" }, \
                   { joint = \"panda_joint6\" }, { joint = \"panda_joint7\" }";

#[test]
fn a_closed_loop_run_keeps_the_fingers_coupled() {
    let dir = scratch("run");
    let text = scenario(
        &dir,
        &format!("gamma = [{READY}, 0.01, 0.01]\ngamma_dot = [0, 0, 0, 0, 0, 0, 0.02, 0.02]"),
        ARM,
    );
    let s = parse_scenario(&text, "coupled.toml", &dir).unwrap();
    let mut samples: Vec<Sample> = Vec::new();
    let out = simulate(
        &s,
        &AtomicBool::new(false),
        &mut |x| {
            samples.push(x.clone());
            Ok(())
        },
        &mut |_| {},
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    let last = samples.last().unwrap();
    assert!(last.t > 0.99);
    // The fingers opened together from 0.01 m at 0.02 m/s (nothing actuates them).
    let (f1, f2) = (last.gamma[6], last.gamma[7]);
    assert!(f1 > 0.02 && f1 < 0.04, "finger 1 at {f1}");
    let worst = samples
        .iter()
        .map(|x| {
            (x.gamma[7] - x.gamma[6])
                .abs()
                .max((x.gamma_dot[7] - x.gamma_dot[6]).abs())
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "the fingers parted by {worst:e}");
    assert!((f1 - f2).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_initial_follower_off_its_leader_and_both_fingers_actuated_are_refused() {
    let dir = scratch("refusals");
    let text = scenario(&dir, &format!("gamma = [{READY}, 0.01, 0.02]"), ARM);
    let e = parse_scenario(&text, "coupled.toml", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("coupled.toml:5:9")
            && e.contains("joint `panda_finger_joint2` follows `panda_finger_joint1`"),
        "{e}"
    );
    // The follower left out of `gamma`'s meaning: set from its leader, accepted.
    let text = scenario(&dir, &format!("gamma = [{READY}, 0.01, 0.01]"), ARM);
    assert!(parse_scenario(&text, "coupled.toml", &dir).is_ok());
    let both = scenario(
        &dir,
        &format!("gamma = [{READY}, 0.01, 0.01]"),
        "{ joint = \"panda_joint1\" }, { joint = \"panda_joint2\" }, { joint = \"panda_joint4\" }, \
         { joint = \"panda_joint5\" }, { joint = \"panda_finger_joint1\" }, \
         { joint = \"panda_finger_joint2\" }",
    );
    let e = parse_scenario(&both, "coupled.toml", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`panda_finger_joint2` and `panda_finger_joint1` are both actuated"),
        "{e}"
    );
    // "all" is every joint but the follower: 7 joint inputs and 6 of the base, one too many
    // for the pseudoinverse.
    let all = scenario(
        &dir,
        &format!("gamma = [{READY}, 0.01, 0.01]"),
        "{ joint = \"all\" }",
    );
    let e = parse_scenario(&all, "coupled.toml", &dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("13 actuated inputs"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
