//! Joint couplings `Γ_f = m Γ_l + o` (URDF mimic joints enforced), on random trees of every
//! joint type with random couplings between their revolute and prismatic joints:
//!
//! - the coupled accelerations are those of the reduced equations of motion
//!   `Gᵀ M G ν̇_r = Gᵀ (Q − c)`, `ν = G ν_r` (the follower's coordinate eliminated), built from
//!   the mass matrix and nonlinear effects of the uncoupled tree — an independent computation;
//! - the coupling force is what inverse dynamics needs beyond the input (`τ_ID − τ = J_cᵀ λ`),
//!   and the reactions of the coupled solve are those of that motion;
//! - superposition `Φ + Ψ u` holds as for the tree (the coupled solve is linear in the input);
//! - an unforced coupled system keeps its energy and momentum and its coupling, integrated;
//! - bad couplings are refused by name.

mod common;

use common::{
    ALL_KINDS, Rng, assert_inverse_dynamics_inverts, assert_unit_solves_are_input_only_solves,
    generalized_acceleration, random_builder, random_input, superposition_gap,
};
use dq::DualQuaternion;
use nalgebra::{DMatrix, DVector};
use smm_dynamics::diagnostics::{dual_momentum, kinetic_energy};
use smm_dynamics::{
    Coupling, CouplingSpec, Input, JointType, Model, ModelError, Rk4, State, Workspace,
    forward_dynamics, forward_kinematics, generalized_forces, joint_rates, mass_matrix,
    nonlinear_effects, state_derivative, state_from_joints,
};
use smm_testkit::relative_gap;

/// A random tree of `n` bodies (joint types cycling through every kind) with up to `couplings`
/// couplings, each between two of its revolute or prismatic joints not coupled yet, with a
/// random multiplier in ±[0.3, 2] and offset in [−0.5, 0.5].
fn coupled_tree(rng: &mut Rng, n: usize, couplings: usize) -> Model {
    let base_mass = rng.uniform(5.0, 500.0);
    let mut builder = random_builder(rng, n, &ALL_KINDS, base_mass, false);
    let mut free: Vec<usize> = (1..n)
        .filter(|k| {
            matches!(
                ALL_KINDS[(k - 1) % ALL_KINDS.len()],
                JointType::Revolute | JointType::Prismatic
            )
        })
        .collect();
    for _ in 0..couplings {
        if free.len() < 2 {
            break;
        }
        let pick = |rng: &mut Rng, free: &mut Vec<usize>| {
            free.swap_remove((rng.next_u64() % free.len() as u64) as usize)
        };
        let (follower, leader) = (pick(rng, &mut free), pick(rng, &mut free));
        let sign = if rng.next_u64().is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        builder.couple(CouplingSpec {
            follower: format!("j{follower}"),
            leader: format!("j{leader}"),
            multiplier: sign * rng.uniform(0.3, 2.0),
            offset: rng.uniform(-0.5, 0.5),
        });
    }
    builder.build().expect("random coupled tree is valid")
}

/// A random state that satisfies the couplings (through [`state_from_joints`]).
fn coupled_state(rng: &mut Rng, model: &Model) -> State {
    let base = DualQuaternion::from_rotation_translation_reference(rng.rotation(), rng.vector(1.0));
    let w_base = DualQuaternion::pure(rng.vector(0.3), rng.vector(0.3));
    let gamma: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.2, 1.2)).collect();
    let rates: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    state_from_joints(model, &base, &w_base, &gamma, &rates)
}

/// The coordinate of a 1-DOF joint in `Γ`.
fn coordinate(model: &Model, joint: usize) -> usize {
    model.joints()[joint].gamma_offset
}

/// `G` ((6 + D) × (6 + D − K)): `ν = G ν_r`, `ν_r` the generalized velocity without the
/// followers' rates; a follower's row is `m` at its leader's column.
fn elimination(model: &Model) -> DMatrix<f64> {
    let n = 6 + model.dof();
    let followers: Vec<usize> = model
        .couplings()
        .iter()
        .map(|c| 6 + coordinate(model, c.follower))
        .collect();
    let kept: Vec<usize> = (0..n).filter(|i| !followers.contains(i)).collect();
    let mut g = DMatrix::zeros(n, kept.len());
    for (col, &i) in kept.iter().enumerate() {
        g[(i, col)] = 1.0;
    }
    for c in model.couplings() {
        let leader_col = kept
            .iter()
            .position(|&i| i == 6 + coordinate(model, c.leader))
            .unwrap();
        g[(6 + coordinate(model, c.follower), leader_col)] = c.multiplier;
    }
    g
}

/// `max_k |J_c,k x|` over the couplings, `x` a `Γ`-shaped vector (of offsets `o` removed if
/// `with_offset`).
fn coupling_gap(model: &Model, x: &[f64], with_offset: bool) -> f64 {
    model
        .couplings()
        .iter()
        .map(|c| {
            let o = if with_offset { c.offset } else { 0.0 };
            (x[coordinate(model, c.follower)] - c.multiplier * x[coordinate(model, c.leader)] - o)
                .abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn coupled_accelerations_solve_the_reduced_equations_of_motion() {
    let mut rng = Rng::new(71);
    let mut coupled = 0;
    for trial in 0..40 {
        let model = coupled_tree(&mut rng, 4 + trial % 10, 1 + trial % 3);
        coupled += model.couplings().len();
        let n = 6 + model.dof();
        let mut ws = Workspace::new(&model);
        let state = coupled_state(&mut rng, &model);
        let input = random_input(&mut rng, &model);
        let (mut m, mut c, mut q) = (DMatrix::zeros(n, n), DVector::zeros(n), DVector::zeros(n));
        mass_matrix(&model, &mut ws, &state, &mut m).unwrap();
        nonlinear_effects(&model, &mut ws, &state, &input.body_wrenches, &mut c).unwrap();
        generalized_forces(&model, &state, &input, &mut q).unwrap();
        let g = elimination(&model);
        let reduced = (g.transpose() * &m * &g).cholesky().unwrap();
        let expected = &g * reduced.solve(&(g.transpose() * (q - c)));

        forward_dynamics(&model, &mut ws, &state, &input).unwrap();
        let ours = generalized_acceleration(&model, &ws);
        let gap = relative_gap(ours.as_slice(), expected.as_slice());
        assert!(
            gap < 1e-10,
            "trial {trial}: ν̇ off the reduced solution by {gap:e}"
        );
        let scale = ws.gamma_ddot().amax().max(1.0);
        assert!(
            coupling_gap(&model, ws.gamma_ddot().as_slice(), false) < 1e-12 * scale,
            "trial {trial}: Γ̈ breaks a coupling"
        );
    }
    assert!(coupled > 40, "only {coupled} couplings were drawn");
}

#[test]
fn the_coupling_force_is_what_inverse_dynamics_adds_and_the_reactions_are_its_motions() {
    let mut rng = Rng::new(73);
    for trial in 0..30 {
        let model = coupled_tree(&mut rng, 5 + trial % 8, 2);
        let mut ws = Workspace::new(&model);
        let state = coupled_state(&mut rng, &model);
        let input = random_input(&mut rng, &model);
        forward_dynamics(&model, &mut ws, &state, &input).unwrap();
        let lambda = ws.coupling_forces().to_vec();
        assert_eq!(lambda.len(), model.couplings().len());
        let mut with_coupling = input.joint_actuation.clone();
        for (c, l) in model.couplings().iter().zip(&lambda) {
            with_coupling[coordinate(&model, c.follower)] += l;
            with_coupling[coordinate(&model, c.leader)] -= c.multiplier * l;
        }
        let what = format!("trial {trial}: τ + J_cᵀ λ");
        let actuation = with_coupling.as_slice();
        assert_inverse_dynamics_inverts(&model, &mut ws, &state, &input, actuation, &what);
    }
}

#[test]
fn a_coupled_solve_is_linear_in_the_input() {
    let mut rng = Rng::new(79);
    for trial in 0..20 {
        let model = coupled_tree(&mut rng, 6 + trial % 6, 2);
        let mut ws = Workspace::new(&model);
        let state = coupled_state(&mut rng, &model);
        let input = random_input(&mut rng, &model);
        assert!(
            superposition_gap(&model, &mut ws, &state, &input) < 1e-10,
            "trial {trial}: Φ + Ψ u"
        );
        assert_unit_solves_are_input_only_solves(&model, &state, &format!("trial {trial}"));
    }
}

#[test]
fn an_unforced_coupled_system_keeps_its_energy_momentum_and_coupling() {
    let mut rng = Rng::new(83);
    for trial in 0..4 {
        let model = coupled_tree(&mut rng, 8, 3);
        let mut state = coupled_state(&mut rng, &model);
        let (mut ws, mut f_ws) = (Workspace::new(&model), Workspace::new(&model));
        forward_kinematics(&model, &mut ws, &state);
        let (e0, h0) = (
            kinetic_energy(&model, &state),
            dual_momentum(&model, &ws, &state),
        );
        let input = Input::zero(&model);
        let mut rk4 = Rk4::new(&model);
        let h = 1e-3;
        for step in 0..2000 {
            rk4.step(
                |_t, s, dx| state_derivative(&model, &mut f_ws, s, &input, dx),
                &mut state,
                step as f64 * h,
                h,
            )
            .unwrap();
        }
        forward_kinematics(&model, &mut ws, &state);
        joint_rates(&model, &mut ws, &state);
        let e = kinetic_energy(&model, &state);
        let dh = dual_momentum(&model, &ws, &state) - h0;
        assert!(
            (e - e0).abs() < 1e-9 * e0,
            "trial {trial}: energy {e0} → {e}"
        );
        assert!(
            dh.to_vec8().amax() < 1e-9 * h0.to_vec8().amax(),
            "trial {trial}: momentum moved by {dh:?}"
        );
        let (gamma, rates) = (state.gamma().to_vec(), ws.gamma_dot().clone());
        assert!(
            coupling_gap(&model, &gamma, true) < 1e-9,
            "trial {trial}: Γ left its coupling by {:e}",
            coupling_gap(&model, &gamma, true)
        );
        assert!(
            coupling_gap(&model, rates.as_slice(), false) < 1e-9,
            "trial {trial}: Γ̇ left its coupling"
        );
        // The followers moved: the coupling was exercised, not idle.
        assert!(model.couplings().iter().all(|c| {
            let f = coordinate(&model, c.follower);
            rates[f].abs() > 0.0
        }));
    }
}

#[test]
fn a_coupling_changes_the_motion() {
    // Without the coupling the same torque on the leader leaves the follower to its own
    // dynamics; with it, the follower turns with the leader.
    let mut rng = Rng::new(89);
    let model = coupled_tree(&mut rng, 8, 1);
    let Coupling {
        follower, leader, ..
    } = model.couplings()[0];
    let mut ws = Workspace::new(&model);
    let state = coupled_state(&mut rng, &model);
    let mut input = Input::zero(&model);
    input.joint_actuation[coordinate(&model, leader)] = 1.0;
    forward_dynamics(&model, &mut ws, &state, &input).unwrap();
    assert!(ws.coupling_forces()[0].abs() > 1e-6);
    let (f, l) = (
        ws.gamma_ddot()[coordinate(&model, follower)],
        ws.gamma_ddot()[coordinate(&model, leader)],
    );
    assert!((f - model.couplings()[0].multiplier * l).abs() < 1e-12 * l.abs().max(1.0));
}

#[test]
fn bad_couplings_are_refused_by_name() {
    let mut rng = Rng::new(97);
    // Joint kinds cycle R, P, S, C, U: j1 R, j2 P, j3 S, j6 R.
    let cases: [(&str, &str, f64, &str); 6] = [
        ("j1", "j9", 1.0, "no joint `j9`"),
        ("j3", "j1", 1.0, "only revolute and prismatic"),
        ("j1", "j1", 1.0, "cannot follow itself"),
        ("j1", "j2", f64::NAN, "finite"),
        ("j1", "j6", 1.0, "already follows"),
        ("j2", "j1", 1.0, "chain"),
    ];
    for (follower, leader, multiplier, why) in cases {
        let mut b = random_builder(&mut rng, 8, &ALL_KINDS, 10.0, false);
        if why == "already follows" || why == "chain" {
            b.couple(CouplingSpec {
                follower: "j1".into(),
                leader: "j2".into(),
                multiplier: 1.0,
                offset: 0.0,
            });
        }
        b.couple(CouplingSpec {
            follower: follower.into(),
            leader: leader.into(),
            multiplier,
            offset: 0.0,
        });
        match b.build() {
            Err(e @ ModelError::Coupling { .. }) => {
                let text = e.to_string();
                assert!(
                    text.contains(why) && text.contains(follower),
                    "{follower} → {leader}: {text}"
                );
            }
            other => panic!("{follower} → {leader} ({why}): {other:?}"),
        }
    }
}
