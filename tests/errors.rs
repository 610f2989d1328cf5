//! Errors, never panics or silent garbage, from the public API.

use cdpr::presets::{self, Design};
use cdpr::workspace::Feasibility;
use cdpr::{CableModel, CdprError};

#[test]
fn a_huge_finite_pose_is_a_geometry_error_not_infinite_lengths() {
    for robot in [
        presets::seed_planar(Design::Reflective),
        presets::seed_spatial(Design::Reflective),
    ] {
        let mut data = robot.data();
        let mut q = robot.home().unwrap().to_vec();
        q[0] = 1e300;
        for model in [CableModel::Point, CableModel::Pulley] {
            let err = robot.inverse_kinematics_mut(&q, model, &mut data).unwrap_err();
            assert!(
                matches!(err, CdprError::NonFiniteGeometry { .. } | CdprError::Pulley { .. }),
                "{model:?}: {err}"
            );
        }
        assert!(!robot
            .wrench_feasible_mut(&q, CableModel::Point, None, &mut data)
            .unwrap());
        assert_eq!(
            robot
                .wrench_feasibility_mut(&q, CableModel::Point, None, &mut data)
                .unwrap(),
            Feasibility::NoGeometry
        );
    }
}

#[test]
fn a_batch_of_partial_rows_says_so() {
    let robot = presets::seed_spatial(Design::Conventional);
    let err = robot
        .wrench_feasible_batch(&[0.0; 9], CableModel::Point, None)
        .unwrap_err();
    let message = err.to_string();
    assert!(message.contains("length 9 is not a multiple of 4"), "{message}");
    let err = robot
        .tensions_batch(
            &[0.0; 5],
            None,
            None,
            None,
            CableModel::Point,
            cdpr::tensions::Method::Exact,
        )
        .unwrap_err();
    assert!(err.to_string().contains("length 5 is not a multiple of 4"), "{err}");
}

#[test]
fn feasibility_tells_the_outcomes_apart() {
    let robot = presets::seed_planar(Design::Conventional);
    let home = robot.home().unwrap().to_vec();
    let mut data = robot.data();
    assert_eq!(
        robot
            .wrench_feasibility_mut(&home, CableModel::Pulley, None, &mut data)
            .unwrap(),
        Feasibility::Feasible
    );
    // Above every pulley: infeasible (cables only pull).
    assert_eq!(
        robot
            .wrench_feasibility_mut(&[0.0, 0.8], CableModel::Point, None, &mut data)
            .unwrap(),
        Feasibility::Infeasible
    );
    // At a frame pulley centre: no geometry.
    assert_eq!(
        robot
            .wrench_feasibility_mut(&[-0.243, 0.57], CableModel::Point, None, &mut data)
            .unwrap(),
        Feasibility::NoGeometry
    );
}
