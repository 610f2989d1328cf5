//! A `Data` sized for another robot is an error at every `*_mut` call, never a panic.

use cdpr::kinematics::CableModel;
use cdpr::{presets, CdprError};

#[test]
fn a_data_of_another_robot_is_an_error_not_a_panic() {
    let planar = presets::seed_planar(presets::Design::Conventional);
    let spatial = presets::seed_spatial(presets::Design::Conventional);
    let mut wrong = planar.data();
    let q = spatial.home().unwrap().to_vec();
    let err = spatial
        .inverse_kinematics_mut(&q, CableModel::Point, &mut wrong)
        .unwrap_err();
    assert!(matches!(err, CdprError::WrongLength { argument: "data", .. }), "{err}");
    let mut out = vec![0.0; spatial.dof()];
    let lengths = vec![0.3; spatial.n_cables()];
    assert!(spatial
        .forward_kinematics_mut(
            &lengths,
            CableModel::Point,
            None,
            &Default::default(),
            &mut wrong,
            &mut out
        )
        .is_err());
    assert!(spatial
        .structure_matrix_mut(&q, CableModel::Pulley, &mut wrong)
        .is_err());
    assert!(spatial.fill_structure_matrix(&mut wrong).is_err());
    assert!(spatial
        .wrench_feasible_mut(&q, CableModel::Point, None, &mut wrong)
        .is_err());
    let mut t = vec![0.0; spatial.n_cables()];
    let w = vec![0.0; spatial.dof()];
    assert!(spatial
        .tensions_for_wrench_mut(
            &q,
            CableModel::Point,
            &w,
            cdpr::tensions::Method::Exact,
            &mut wrong,
            &mut t
        )
        .is_err());
    assert!(spatial
        .forward_dynamics_mut(&q, &w, &t, CableModel::Point, None, &mut wrong, &mut out)
        .is_err());
    assert!(spatial
        .initial_estimate_mut(&lengths, CableModel::Point, &mut wrong, &mut out)
        .is_err());
}
