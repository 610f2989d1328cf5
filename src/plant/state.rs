//! What the plant is doing at one instant.

/// The plant's state after the last `reset` or `step`, per cable where it has one entry each.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// Time since the reset (s).
    pub time: f64,
    /// Pose coordinates q (dof).
    pub pose: Vec<f64>,
    /// Their time derivatives q̇ (as in `Robot::simulate`).
    pub velocity: Vec<f64>,
    /// Winch angles α (rad).
    pub angles: Vec<f64>,
    /// Winch rates α̇ (rad/s).
    pub rates: Vec<f64>,
    /// Unstrained lengths L0 = L0,0 − r·α (m); rigid cables: the lengths.
    pub unstrained_lengths: Vec<f64>,
    /// Cable lengths l of the plant's model (m).
    pub lengths: Vec<f64>,
    /// Their time derivatives l̇ (m/s).
    pub length_rates: Vec<f64>,
    /// Cable tensions T (N): elastic, the spring–damper's; rigid, the applied clip(t_cmd, 0, t_max).
    pub tensions: Vec<f64>,
    /// The cable carries no tension (T = 0).
    pub slack: Vec<bool>,
}

impl PlantState {
    pub(crate) fn new(dof: usize, n: usize) -> PlantState {
        let zeros = |len: usize| vec![0.0; len];
        PlantState {
            time: 0.0,
            pose: zeros(dof),
            velocity: zeros(dof),
            angles: zeros(n),
            rates: zeros(n),
            unstrained_lengths: zeros(n),
            lengths: zeros(n),
            length_rates: zeros(n),
            tensions: zeros(n),
            slack: vec![false; n],
        }
    }
}
