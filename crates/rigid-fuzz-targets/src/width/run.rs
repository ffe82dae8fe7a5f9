// The operation table of the differential target: op number → check. A number never changes
// meaning; new operations are appended at the end (the corpus files carry their op byte).

/// Run operation `op` on the floats `v` (see `kernels.rs`).
pub(crate) fn run(op: u8, v: &[Real], par: Par) {
    match op {
        // SO(3) representations (`rotations.rs`).
        0 => exp_to_quats(v, par),
        1 => exp_to_mats(v, par),
        2 => log_from_quats(v, par),
        3 => log_from_mats(v, par),
        4 => quats_to_mats(v, par),
        5 => mats_to_quats(v, par),
        6 => normalize_quats(v, par),
        7 => canonicalize_quats(v, par),
        // Points and poses (`poses.rs`).
        8 => transform_points(v, par),
        9 => transform_by_poses(v, par),
        10 => compose_poses(v, par),
        11 => inverse_poses(v, par),
        12 => exp_poses(v, par),
        13 => log_poses(v, par),
        // Euler angles (`euler.rs`).
        14 => quats_to_euler(v, par),
        15 => mats_to_euler(v, par),
        16 => euler_to(v, par),
        // Adjoints, one-pose compositions, indexed transforms (`poses.rs`).
        17 => adjoint_act(v, par),
        18 => adjoint_act_one(v, par),
        19 => compose_one(v, par),
        20 => transform_indexed(v, par),
        // SO(2), SE(2) and angles (`planar.rs`).
        21 => planar_compose(v, par),
        22 => planar_exp_log(v, par),
        23 => planar_act(v, par),
        24 => angles(v, par),
        // Trajectories and interpolation (`trajectory.rs`).
        25 => relative_accumulate(v, par),
        26 => integrate(v, par),
        27 => slerp(v, par),
        28 => interpolate(v, par),
        29 => sample_deskew(v, par),
        // Averages (`average.rs`).
        30 => average_quats(v, par),
        31 => average_grouped(v, par),
        32 => angle_means(v, par),
        // Point-set registration (`registration.rs`).
        _ => registration(v, par),
    }
}
