//! The articulated-body solver (the default), the tree elimination of (2.79) and the dense
//! Algorithm 1 agree, accelerations and reactions.

mod common;

use common::{
    ALL_KINDS, Rng, assert_unit_solves_are_input_only_solves, random_input, random_state,
    random_tree, superposition_gap,
};
use nalgebra::{DMatrix, DVector};
use smm_dynamics::dense::{DenseWorkspace, forward_dynamics_dense};
use smm_dynamics::tree::{TreeWorkspace, forward_dynamics_tree};
use smm_dynamics::{
    DynamicsError, UnitInput, Workspace, factorize, forward_dynamics, forward_kinematics,
    joint_reactions, solve_unit, solve_unit_into, solve_units_into, stage_derivative,
    state_derivative,
};
use smm_testkit::relative_gap;

#[test]
fn articulated_tree_and_dense_solvers_agree_on_random_trees() {
    let mut rng = Rng::new(7);
    for trial in 0..40 {
        let n = 2 + trial % 9;
        let base_mass = rng.uniform(5.0, 500.0);
        let model = random_tree(&mut rng, n, &ALL_KINDS, base_mass);
        let mut ws = Workspace::new(&model);
        let mut tree = TreeWorkspace::new(&model);
        let mut dense = DenseWorkspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        let flat = |ws: &Workspace| -> (Vec<f64>, Vec<f64>) {
            let y = (0..n)
                .flat_map(|i| ws.y_dot(i).to_vec8().as_slice().to_vec())
                .collect();
            (y, ws.gamma_ddot().as_slice().to_vec())
        };
        forward_dynamics(&model, &mut ws, &state, &input).unwrap();
        let (y_aba, g_aba) = flat(&ws);
        let mut t_aba = vec![0.0; model.n_reactions()];
        joint_reactions(&model, &ws, &mut t_aba).unwrap();
        forward_dynamics_tree(&model, &mut ws, &mut tree, &state, &input).unwrap();
        let (y_tree, g_tree) = flat(&ws);
        forward_dynamics_dense(&model, &mut ws, &mut dense, &state, &input).unwrap();
        let (y_dense, g_dense) = flat(&ws);
        for (what, y, g, t) in [
            ("tree", &y_tree, &g_tree, tree.reactions()),
            ("dense", &y_dense, &g_dense, dense.reactions()),
        ] {
            assert!(
                relative_gap(y, &y_aba) < 1e-10,
                "trial {trial}: 𝒴̇ of {what} differs"
            );
            assert!(
                relative_gap(g, &g_aba) < 1e-10,
                "trial {trial}: Γ̈ of {what} differs"
            );
            assert!(
                relative_gap(t.as_slice(), &t_aba) < 1e-10,
                "trial {trial}: 𝒯 of {what} differs"
            );
        }
    }
}

/// An integrator's stage without the inertial poses gives the same `ẋ` bit for bit as the full
/// evaluation, on random trees of every joint type, and leaves the workspace's poses as they
/// were: those of the last kinematics evaluation, of another state here.
#[test]
fn a_stage_without_the_inertial_poses_has_the_same_state_derivative() {
    let mut rng = Rng::new(23);
    for trial in 0..40 {
        let n = 2 + trial % 9;
        let base_mass = rng.uniform(5.0, 500.0);
        let model = random_tree(&mut rng, n, &ALL_KINDS, base_mass);
        let mut ws = Workspace::new(&model);
        let earlier = random_state(&mut rng, &model, &mut ws);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        let mut full = DVector::zeros(model.state_len());
        state_derivative(&model, &mut ws, &state, &input, &mut full).unwrap();
        forward_kinematics(&model, &mut ws, &earlier);
        let poses = |ws: &Workspace| -> Vec<_> { (0..n).map(|i| ws.body_pose(i)).collect() };
        let before = poses(&ws);
        let mut stage = DVector::zeros(model.state_len());
        stage_derivative(&model, &mut ws, &state, &input, &mut stage).unwrap();
        assert_eq!(stage, full, "trial {trial}");
        assert_eq!(
            poses(&ws),
            before,
            "trial {trial}: the poses are the earlier state's"
        );
        assert_ne!(before[n - 1], {
            forward_kinematics(&model, &mut ws, &state);
            ws.body_pose(n - 1)
        });
    }
}

/// One factorization, several right-hand sides: the full response is the drift plus the sum of
/// the responses to each unit input, `𝒴̇ = Φ(x) + Ψ(x) u` (3.38), and likewise for `Γ̈`.
#[test]
fn responses_superpose_over_one_factorization() {
    let mut rng = Rng::new(29);
    for trial in 0..10 {
        let model = random_tree(&mut rng, 3 + trial % 6, &ALL_KINDS, 30.0);
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        assert!(
            superposition_gap(&model, &mut ws, &state, &input) < 1e-10,
            "trial {trial}: Φ + Ψu differs from the full solve"
        );
    }
}

/// A unit input's solve (`solve_unit`, the linearization's columns) is the input-only solve of
/// that input, on random trees of every joint type; an index past the inputs, and a state of
/// another length, are refused.
#[test]
fn unit_solves_are_the_input_only_solves_of_unit_inputs() {
    let mut rng = Rng::new(31);
    for trial in 0..10 {
        let model = random_tree(&mut rng, 3 + trial % 6, &ALL_KINDS, 30.0);
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        assert_unit_solves_are_input_only_solves(&model, &state, &format!("trial {trial}"));
        factorize(&model, &mut ws, &state).unwrap();
        for unit in [UnitInput::Actuation(model.dof()), UnitInput::BaseWrench(6)] {
            let err = solve_unit(&model, &mut ws, &state, unit).unwrap_err();
            assert!(matches!(err, DynamicsError::OutOfRange { .. }), "{err}");
        }
        let mut short = state.clone();
        short.x = short.x.rows(0, model.state_len() - 1).into_owned();
        let err = solve_unit(&model, &mut ws, &short, UnitInput::Actuation(0)).unwrap_err();
        assert!(matches!(err, DynamicsError::Length { .. }), "{err}");
        // Slices of other lengths than D and 6N, and matrices of other shapes, are refused.
        let (d, n6) = (model.dof(), 6 * model.n_bodies());
        for (g, y) in [(d + 1, n6), (d, n6 - 1)] {
            let (mut gamma_ddot, mut y_dot) = (vec![0.0; g], vec![0.0; y]);
            let unit = UnitInput::Actuation(0);
            let err = solve_unit_into(&model, &mut ws, &state, unit, &mut gamma_ddot, &mut y_dot)
                .unwrap_err();
            assert!(matches!(err, DynamicsError::Length { .. }), "{err}");
            let (mut gamma_ddot, mut y_dot) = (DMatrix::zeros(g, 2), DMatrix::zeros(y, 2));
            let units = [UnitInput::Actuation(0), UnitInput::BaseWrench(0)];
            let err =
                solve_units_into(&model, &mut ws, &state, &units, &mut gamma_ddot, &mut y_dot)
                    .unwrap_err();
            assert!(matches!(err, DynamicsError::Length { .. }), "{err}");
        }
        let (mut gamma_ddot, mut y_dot) = (DMatrix::zeros(d, 1), DMatrix::zeros(n6, 2));
        let units = [UnitInput::Actuation(0), UnitInput::BaseWrench(0)];
        let err = solve_units_into(&model, &mut ws, &state, &units, &mut gamma_ddot, &mut y_dot)
            .unwrap_err();
        assert!(matches!(err, DynamicsError::Length { .. }), "{err}");
    }
}

/// Every entry of the state and of the input is checked: a NaN or ±∞ anywhere is refused, huge
/// finite values are not (the check's products `x · 0` stay 0 for them).
#[test]
fn a_non_finite_entry_anywhere_is_refused() {
    let mut rng = Rng::new(61);
    let model = random_tree(&mut rng, 6, &ALL_KINDS, 30.0);
    let mut ws = Workspace::new(&model);
    let state = random_state(&mut rng, &model, &mut ws);
    let input = random_input(&mut rng, &model);
    let refused = |state: &smm_dynamics::State, input: &smm_dynamics::Input, ws: &mut Workspace| {
        matches!(
            forward_dynamics(&model, ws, state, input),
            Err(DynamicsError::NonFinite { .. })
        )
    };
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for k in 0..model.state_len() {
            let mut s = state.clone();
            s.x[k] = bad;
            assert!(refused(&s, &input, &mut ws), "state entry {k} = {bad}");
        }
        for k in 0..model.dof() {
            let mut u = input.clone();
            u.joint_actuation[k] = bad;
            assert!(refused(&state, &u, &mut ws), "actuation {k} = {bad}");
        }
        for b in 0..model.n_bodies() {
            let mut u = input.clone();
            u.body_wrenches[b].d.z = bad;
            assert!(refused(&state, &u, &mut ws), "wrench {b} = {bad}");
        }
        let mut u = input.clone();
        u.base_wrench.r.x = bad;
        assert!(refused(&state, &u, &mut ws), "base wrench = {bad}");
    }
    let mut huge = input.clone();
    huge.joint_actuation[0] = 1e300;
    assert!(!refused(&state, &huge, &mut ws));
}
