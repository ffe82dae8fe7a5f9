//! The command line (clap derive).

use clap::{Args, Parser, Subcommand, ValueEnum};

const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (git ",
    env!("RIGID_GIT_REV"),
    ")"
);

/// Rigid-body motion on Arrow files: rotations, poses, points, in batch.
#[derive(Parser, Debug)]
#[command(
    name = "rigid",
    version = VERSION,
    about = "Rigid-body motion on Arrow IPC, Parquet, LAS/LAZ and TUM/KITTI files: convert rotations, \
             transform and de-skew point clouds, compose, invert and integrate poses, average \
             rotations, validate, align point sets, benchmark",
    after_help = "Example:\n  rigid generate points cloud.arrow --n 1000000\n  \
                  rigid transform cloud.arrow moved.arrow --pose 1,0,0,0.7071068,0,0,0.7071068\n  \
                  rigid inspect moved.arrow\n  \
                  rigid validate moved.arrow\n\n\
                  Inputs are recognised by their content: Arrow IPC (file or stream), Parquet, \
                  LAS/LAZ, TUM and KITTI trajectories; a directory is a dataset of such files \
                  (`-` is stdin: IPC and text only). OUT's extension picks its format (`.arrow`, \
                  `.feather`, `.ipc`: IPC file; `.arrows`: IPC stream; `.parquet`; `.las`; `.laz`; \
                  `.tum`; `.kitti`; `-`: stdout, an IPC stream), `--format` overrides. Columns are found by name (CONVENTIONS.md in the rigid repository): \
                  x,y,z; qw,qx,qy,qz; rx,ry,rz; r00..r22; roll,pitch,yaw; tx,ty,tz+qw..qz; \
                  vx..vz,wx..wz; other layouts and names with --points, --quat and \
                  --quat-order, --translation, --matrix. Column, value and output options belong \
                  to the commands that use them: `rigid COMMAND --help` lists them.\nExit codes: 0 success, 1 data or I/O error, 2 usage error, 3 rows failed \
                  `rigid validate`."
)]
pub struct Cli {
    /// Shared options.
    #[command(flatten)]
    pub global: Global,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// Options every command accepts (before or after the command name).
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Global options")]
pub struct Global {
    /// No messages on stderr except errors, no progress bar.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Use at most N threads (default: all cores).
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
}

/// `--points`: the commands that read points.
#[derive(Args, Debug, Clone, Default)]
#[command(next_help_heading = "Column options")]
pub struct PointArgs {
    /// The points: one column (a FixedSizeList<float, 3> or Struct{x, y, z}) or three flat
    /// columns A,B,C in x, y, z order (default: x,y,z, else X,Y,Z, else the one list/struct
    /// column; both x,y,z and X,Y,Z is an error asking for this flag).
    #[arg(long, value_name = "COL|A,B,C")]
    pub points: Option<String>,
}

/// `--quat`, `--quat-order`: the commands that read quaternions or poses.
#[derive(Args, Debug, Clone, Default)]
#[command(next_help_heading = "Column options")]
pub struct QuatArgs {
    /// The quaternions: one FixedSizeList<float, 4> column or four flat columns A,B,C,D; both
    /// need --quat-order (default: qw,qx,qy,qz, else the one list-of-4 column).
    #[arg(long, value_name = "COL|A,B,C,D")]
    pub quat: Option<String>,
    /// Component order of a FixedSizeList quaternion column or of the four columns of
    /// --quat A,B,C,D (no default; qw..qz need none).
    #[arg(long, value_enum)]
    pub quat_order: Option<QuatOrderArg>,
}

/// `--translation`: the commands that read poses.
#[derive(Args, Debug, Clone, Default)]
#[command(next_help_heading = "Column options")]
pub struct PoseArgs {
    /// A pose's translation: one column (a FixedSizeList<float, 3> or Struct{x, y, z}) or three
    /// flat columns A,B,C (default: tx,ty,tz; else, when the file has a quaternion and no
    /// tx/ty/tz, its one list/struct column of 3 that is not --points, as Rerun writes poses).
    #[arg(long, value_name = "COL|A,B,C")]
    pub translation: Option<String>,
}

/// `--matrix`, `--matrix-order`: the commands that read rotation matrices.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Column options")]
pub struct MatrixArgs {
    /// The matrix column (a FixedSizeList<float, 9> or arrow.fixed_shape_tensor).
    #[arg(long, value_name = "COL")]
    pub matrix: Option<String>,
    /// Element order of a list-of-9 matrix column.
    #[arg(long, value_enum, default_value_t = MatrixOrderArg::RowMajor)]
    pub matrix_order: MatrixOrderArg,
}

/// `--invalid`, `--nulls`: what to do with bad values in the columns a command reads.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Value options")]
pub struct ValueArgs {
    /// Invalid rotation or pose values (zero quaternion, det ≤ 0, NaN): an error naming the
    /// row, or NaN in that row.
    #[arg(long, value_enum, default_value_t = InvalidArg::Error)]
    pub invalid: InvalidArg,
    /// Nulls in a used column: an error naming the column and row, or passed through.
    #[arg(long, value_enum, default_value_t = NullsArg::Error)]
    pub nulls: NullsArg,
}

/// `--invalid` alone, for the commands that aggregate: their output has no row to keep a
/// null in, so nulls in a used column are always an error there.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Value options")]
pub struct InvalidArgs {
    /// Invalid rotation values (zero quaternion, NaN): an error naming the row, or a NaN result
    /// for the set or group that holds the row.
    #[arg(long, value_enum, default_value_t = InvalidArg::Error)]
    pub invalid: InvalidArg,
}

/// The option groups of the commands that read poses (or quaternions) and write them row by
/// row: compose, invert, relative, accumulate.
#[derive(Args, Debug, Clone)]
pub struct PoseOpArgs {
    /// Quaternion columns.
    #[command(flatten)]
    pub quat: QuatArgs,
    /// Pose columns.
    #[command(flatten)]
    pub pose: PoseArgs,
    /// Bad values.
    #[command(flatten)]
    pub values: ValueArgs,
    /// The output.
    #[command(flatten)]
    pub out: OutputArgs,
}

/// `--compression`: the commands that write an Arrow output.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Output options")]
pub struct OutputArgs {
    /// Compression of the output: IPC record batches none|lz4|zstd (default none); Parquet
    /// column chunks none|snappy|gzip|lz4|zstd (default zstd); LAS, LAZ and text take none.
    #[arg(long, value_enum)]
    pub compression: Option<CompressionArg>,
    /// OUT's format. Default: from OUT's extension (.arrow, .feather, .ipc: file; .arrows:
    /// stream; .parquet; .las; .laz; .tum; .kitti; `-`: stream); needed for any other
    /// extension. `-` takes `file` only when stdout is redirected into a regular file
    /// (`> out.arrow`), not a pipe; LAS and LAZ cannot go to stdout.
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<OutFormatArg>,
}

/// `--compression`.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum CompressionArg {
    /// Uncompressed.
    None,
    /// LZ4 frame.
    Lz4,
    /// Zstandard.
    Zstd,
    /// Snappy (Parquet).
    Snappy,
    /// Gzip (Parquet).
    Gzip,
}

/// `--invalid`.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum InvalidArg {
    /// Fail, naming the row.
    Error,
    /// Write NaN in that row.
    Nan,
}

/// `--nulls`.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum NullsArg {
    /// Fail, naming the column and row.
    Error,
    /// Keep the null bits; the values under them are computed as stored.
    Pass,
}

/// `--quat-order`.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum QuatOrderArg {
    /// Scalar first.
    Wxyz,
    /// Scalar last (ROS, Rerun, TUM).
    Xyzw,
}

/// `--matrix-order`.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum MatrixOrderArg {
    /// r00, r01, r02, r10, …
    RowMajor,
    /// r00, r10, r20, r01, … (Rerun).
    ColumnMajor,
}

/// `--format` of a command's output.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutFormatArg {
    /// The IPC file format (Feather v2), what file readers (`pyarrow.ipc.open_file`,
    /// `polars.read_ipc`) take.
    File,
    /// The IPC stream format, what a pipe carries (`pyarrow.ipc.open_stream`).
    Stream,
    /// Apache Parquet (zstd unless --compression says otherwise).
    Parquet,
    /// ASPRS LAS point cloud.
    Las,
    /// LAZ (LASzip-compressed LAS).
    Laz,
    /// TUM trajectory text: t tx ty tz qx qy qz qw per line.
    Tum,
    /// KITTI trajectory text: the 12 numbers of [R | p] row-major per line.
    Kitti,
}

/// A representation for `convert`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rep {
    /// Unit quaternion qw, qx, qy, qz.
    Quat,
    /// Rotation vector rx, ry, rz (radians, angle in [0, π]).
    Rotvec,
    /// Rotation matrix r00 … r22, row-major.
    Matrix,
    /// Euler Z-Y-X roll, pitch, yaw (radians) with a gimbal_lock column.
    #[value(name = "euler-zyx")]
    EulerZyx,
    /// SE(3) pose tx, ty, tz, qw, qx, qy, qz.
    Pose,
    /// SE(3) twist vx, vy, vz, wx, wy, wz (linear part first).
    Twist,
}

/// `integrate --frame`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameArg {
    /// ω in the world frame: q_k = exp([0, ω dt/2]) ∘ q_(k−1).
    World,
    /// ω in the body frame (a gyroscope): q_k = q_(k−1) ∘ exp([0, ω dt/2]).
    Body,
}

/// `average --method`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    /// The iterative weighted (geodesic, Karcher) mean, started from the chordal average.
    Geodesic,
    /// The chordal (Markley) average, closed form.
    Chordal,
}

/// What `generate` makes.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A lidar-like point cloud: x, y, z, intensity, frame.
    Points,
    /// Noisy rotations around a few true orientations: group, qw, qx, qy, qz.
    Rotations,
    /// A smooth trajectory: t, tx, ty, tz, qw, qx, qy, qz.
    Poses,
    /// Twists vx, vy, vz, wx, wy, wz with a time step dt.
    Twists,
}

/// `--float`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FloatArg {
    /// Float32 columns.
    F32,
    /// Float64 columns.
    F64,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Convert rotations or poses to another representation, or a file to another format.
    #[command(
        after_help = "Example:\n  rigid convert rotations.arrow matrices.arrow --to matrix\n  \
                            rigid convert poses.arrow twists.arrow --to twist\n  \
                            rigid convert scan.laz cloud.parquet\n  \
                            cat q.arrows | rigid convert - - --from quat --to euler-zyx > e.arrows\n\n\
                            --from is inferred when the input holds one representation (a pose's \
                            tx..tz with qw..qz is a pose). The new columns stand where the old \
                            ones stood; every other column passes through unchanged."
    )]
    Convert {
        /// Input file (`-`: stdin).
        input: String,
        /// Output file (`-`: stdout; `.arrows`: stream format).
        output: String,
        /// The representation to write (without it, only the file format changes: every
        /// column is written as it is, in OUT's format).
        #[arg(long, value_enum)]
        to: Option<Rep>,
        /// The representation to read (inferred when only one is present).
        #[arg(long, value_enum, requires = "to")]
        from: Option<Rep>,
        /// Quaternion columns.
        #[command(flatten)]
        quat: QuatArgs,
        /// Pose columns.
        #[command(flatten)]
        pose_args: PoseArgs,
        /// Matrix columns.
        #[command(flatten)]
        matrix: MatrixArgs,
        /// Bad values.
        #[command(flatten)]
        values: ValueArgs,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Apply a pose (or a pose per point) to the points x, y, z.
    #[command(
        after_help = "Example:\n  rigid transform cloud.arrow world.arrow --pose 1,2,0,1,0,0,0\n  \
                            rigid transform cloud.arrow world.arrow --poses trajectory.arrow --index frame\n  \
                            rigid transform world.arrow body.arrow --pose 1,2,0,1,0,0,0 --inverse\n\n\
                            A pose is world-from-body: s_W = R(q) s_B + t, given as \
                            tx,ty,tz,qw,qx,qy,qz. NaN points stay NaN."
    )]
    Transform {
        /// Input file (`-`: stdin).
        input: String,
        /// Output file (`-`: stdout).
        output: String,
        /// One pose "tx,ty,tz,qw,qx,qy,qz" for every point.
        #[arg(
            long,
            allow_hyphen_values = true,
            conflicts_with = "poses",
            required_unless_present = "poses"
        )]
        pose: Option<String>,
        /// A file of poses; each point takes the pose on row --index of it.
        #[arg(long, requires = "index")]
        poses: Option<String>,
        /// The integer column of 0-based rows of POSES.
        #[arg(
            long,
            requires = "poses",
            conflicts_with = "pose",
            value_name = "COLUMN"
        )]
        index: Option<String>,
        /// Apply the inverse pose(s) (world to body).
        #[arg(long)]
        inverse: bool,
        /// Point columns.
        #[command(flatten)]
        points_args: PointArgs,
        /// Quaternion columns.
        #[command(flatten)]
        quat: QuatArgs,
        /// Pose columns.
        #[command(flatten)]
        pose_args: PoseArgs,
        /// Bad values.
        #[command(flatten)]
        values: ValueArgs,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Compose poses or quaternions row by row: a ∘ b (B may have one row).
    #[command(
        after_help = "Example:\n  rigid compose world_from_body.arrow body_from_sensor.arrow world_from_sensor.arrow\n\n\
                            Row k of the output is A_k ∘ B_k (or A_k ∘ B_0 when B has one row); \
                            A's other columns pass through."
    )]
    Compose {
        /// The left factors.
        a: String,
        /// The right factors.
        b: String,
        /// Output file.
        output: String,
        /// Columns, bad values, the output.
        #[command(flatten)]
        opts: PoseOpArgs,
    },
    /// Invert poses or quaternions row by row.
    #[command(after_help = "Example:\n  rigid invert world_from_body.arrow body_from_world.arrow")]
    Invert {
        /// Input file.
        input: String,
        /// Output file.
        output: String,
        /// Columns, bad values, the output.
        #[command(flatten)]
        opts: PoseOpArgs,
    },
    /// A trajectory's steps: row 0 is x_0, row k is x_k ⊖ x_(k−1) = x_(k−1)⁻¹ x_k.
    #[command(
        after_help = "Example:\n  rigid relative trajectory.arrow steps.arrow\n  \
                            rigid accumulate steps.arrow trajectory-again.arrow"
    )]
    Relative {
        /// Input file.
        input: String,
        /// Output file.
        output: String,
        /// Columns, bad values, the output.
        #[command(flatten)]
        opts: PoseOpArgs,
    },
    /// Cumulative composition: row k is r_0 ⊕ r_1 ⊕ … ⊕ r_k (the inverse of `relative`).
    #[command(after_help = "Example:\n  rigid accumulate steps.arrow trajectory.arrow")]
    Accumulate {
        /// Input file.
        input: String,
        /// Output file.
        output: String,
        /// Columns, bad values, the output.
        #[command(flatten)]
        opts: PoseOpArgs,
    },
    /// Integrate angular velocities wx, wy, wz (rad/s) into orientations qw..qz.
    #[command(
        after_help = "Example:\n  rigid integrate gyro.arrow attitude.arrow --frame body --time t\n  \
                            rigid integrate omega.arrow q.arrow --frame world --initial 1,0,0,0\n\n\
                            Steps come from a duration column (`--dt`, default `dt`, seconds, \
                            each ≥ 0) or from a time-stamp column (`--time`, seconds, strictly \
                            increasing; dt_0 = 0): durations given to --time are an error naming \
                            the first row that does not increase. Row k holds the orientation \
                            after step k; the input columns are kept and qw..qz appended."
    )]
    Integrate {
        /// Input file.
        input: String,
        /// Output file.
        output: String,
        /// The frame ω is expressed in.
        #[arg(long, value_enum)]
        frame: FrameArg,
        /// Time-stamp column in seconds, strictly increasing (instead of a dt column).
        #[arg(long, value_name = "COL")]
        time: Option<String>,
        /// The duration column in seconds (each step's dt ≥ 0).
        #[arg(
            long,
            default_value = "dt",
            value_name = "COL",
            conflicts_with = "time"
        )]
        dt: String,
        /// The orientation before the first step, "qw,qx,qy,qz" (default identity).
        #[arg(long, allow_hyphen_values = true)]
        initial: Option<String>,
        /// Bad values.
        #[command(flatten)]
        values: ValueArgs,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Average rotations, per group: one row per group in ascending key order.
    #[command(
        after_help = "Example:\n  rigid average rotations.arrow mean.arrow --group group\n  \
                            rigid average rotations.arrow mean.arrow --weight w --method chordal\n\n\
                            Output columns: the group column (under its name), qw, qx, qy, qz, \
                            iterations, residual, converged, unique."
    )]
    Average {
        /// Input file.
        input: String,
        /// Output file.
        output: String,
        /// A non-negative weight column.
        #[arg(long, value_name = "COL")]
        weight: Option<String>,
        /// An integer, string or dictionary column to group by.
        #[arg(long, value_name = "COL")]
        group: Option<String>,
        /// Averaging method.
        #[arg(long, value_enum, default_value_t = MethodArg::Geodesic)]
        method: MethodArg,
        /// Stop when the update is below this (radians; default 1e-12 f64, 1e-6 f32).
        #[arg(long)]
        tolerance: Option<f64>,
        /// Cap on iterations of the geodesic mean (default 100).
        #[arg(long)]
        max_iterations: Option<usize>,
        /// Quaternion columns.
        #[command(flatten)]
        quat: QuatArgs,
        /// Bad values.
        #[command(flatten)]
        values: InvalidArgs,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Write synthetic data of realistic shape.
    #[command(
        after_help = "Example:\n  rigid generate points cloud.arrow --n 1000000 --seed 7\n  \
                            rigid generate poses trajectory.arrow --n 1000 --float f32"
    )]
    Generate {
        /// What to generate.
        #[arg(value_enum)]
        kind: Kind,
        /// Output file.
        output: String,
        /// Number of rows.
        #[arg(long)]
        n: u64,
        /// Random seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Float type of the columns.
        #[arg(long, value_enum, default_value_t = FloatArg::F64)]
        float: FloatArg,
        /// Rows per record batch.
        #[arg(long, default_value_t = 65536)]
        batch_size: usize,
        /// Points: number of frames (values of the `frame` column); rotations: number of groups.
        #[arg(long, default_value_t = 100)]
        groups: u32,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Show a file's schema, rows, batches and recognised roles.
    #[command(
        after_help = "Example:\n  rigid inspect cloud.arrow\n  rigid inspect cloud.arrow --json"
    )]
    Inspect {
        /// Input file (`-`: stdin).
        input: String,
        /// Print JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Point columns.
        #[command(flatten)]
        points_args: PointArgs,
        /// Quaternion columns.
        #[command(flatten)]
        quat: QuatArgs,
        /// Pose columns.
        #[command(flatten)]
        pose_args: PoseArgs,
        /// Matrix columns.
        #[command(flatten)]
        matrix: MatrixArgs,
    },
    /// Check a file of rotations or poses: quaternion norms, matrix orthogonality and
    /// determinant, non-finite values; exit 0 when every row passes, 3 when rows fail.
    #[command(after_help = "Example:\n  rigid validate rotations.arrow\n  \
                            rigid validate poses.arrow --tolerance 1e-6 --json > report.json\n\n\
                            Checks every role the file holds: quaternions qw..qz (error |‖q‖ − 1|), \
                            matrices r00..r22 (‖RᵀR − I‖_F and |det R − 1|; det ≤ 0 always fails) \
                            and poses tx..tz+qw..qz (|‖q‖ − 1|). A non-finite value or a zero \
                            quaternion fails its row. Rows are 0-based over the whole file. \
                            Default tolerance: 1e-5 for Float32 data, 1e-10 for Float64.\n\
                            --json prints {\"rows\", \"ok\", \"checks\": [{\"name\", \"max_error\", \
                            \"median_error\", \"failing_rows\" (the first 1000), \"non_finite\", \
                            \"failing_count\"}]}; otherwise a table.\n\
                            Exit codes: 0 all rows pass, 3 rows fail, 1 data or I/O error, 2 usage error.")]
    Validate {
        /// Input file (`-`: stdin).
        input: String,
        /// The largest error a row may have, for every check (finite, ≥ 0).
        #[arg(long, allow_hyphen_values = true)]
        tolerance: Option<f64>,
        /// Print the report as one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Quaternion columns.
        #[command(flatten)]
        quat: QuatArgs,
        /// Pose columns.
        #[command(flatten)]
        pose_args: PoseArgs,
        /// Matrix columns.
        #[command(flatten)]
        matrix: MatrixArgs,
    },
    /// The pose (and optionally the scale) mapping the points of A onto those of B
    /// (Kabsch/Umeyama; row i of A corresponds to row i of B), written as one row.
    #[command(
        after_help = "Example:\n  rigid align scan.arrow model.arrow model_from_scan.arrow\n  \
                            rigid align a.arrow b.arrow b_from_a.arrow --weight confidence --scale\n\n\
                            Reads the points x, y, z of both files. Writes one row: tx, ty, tz, \
                            qw, qx, qy, qz (B-from-A: b ≈ s R(q) a + t, qw ≥ 0), rmsd = \
                            sqrt(mean ‖b_i − (s R a_i + t)‖²) (weighted mean with --weight), and \
                            scale with --scale. Float32 columns when both inputs are Float32, \
                            Float64 otherwise. Fewer than 3 points, collinear or coincident \
                            points and different row counts are errors."
    )]
    Align {
        /// The points to move (A).
        a: String,
        /// The target points (B).
        b: String,
        /// Output file.
        output: String,
        /// A non-negative weight column of A.
        #[arg(long, value_name = "COL")]
        weight: Option<String>,
        /// Also estimate a uniform scale (Umeyama).
        #[arg(long)]
        scale: bool,
        /// Point columns.
        #[command(flatten)]
        points_args: PointArgs,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Move every point of a scan by the pose of a trajectory at the point's own time stamp
    /// (de-skewing a lidar sweep): p' = T(t_i) p_i.
    #[command(
        after_help = "Example:\n  rigid deskew sweep.arrow traj.tum world.arrow --time t\n  \
                            rigid deskew scan.las traj.arrow out.las --time gps_time --time-offset 1e9 --clamp\n\n\
                            SCAN's points (x, y, z, X, Y, Z, a list or a struct; --points) at the \
                            times of its column --time (seconds, Float32 or Float64, plus \
                            --time-offset) are moved by TRAJ's pose (tx..tz, qw..qz) interpolated \
                            at that time: slerp of the rotation, linear translation. TRAJ's time \
                            column (--traj-time, default t, seconds) must be finite and strictly \
                            ascending; TRAJ is read whole (at most 4 Mi poses), SCAN is streamed. \
                            A point time outside TRAJ's range is an error naming the row, unless \
                            --clamp (the first or last pose). Every other column passes through."
    )]
    Deskew {
        /// The points (`-`: stdin).
        scan: String,
        /// The trajectory: poses with time stamps.
        traj: String,
        /// Output file (`-`: stdout).
        output: String,
        /// SCAN's time-stamp column (seconds, Float32 or Float64).
        #[arg(long, value_name = "COL")]
        time: String,
        /// TRAJ's time-stamp column (seconds, strictly ascending).
        #[arg(long, value_name = "COL", default_value = "t")]
        traj_time: String,
        /// Seconds added to every point time before interpolating (e.g. 1e9: LAS 1.4 adjusted
        /// GPS time to GPS seconds).
        #[arg(
            long,
            value_name = "S",
            default_value_t = 0.0,
            allow_hyphen_values = true
        )]
        time_offset: f64,
        /// Points outside TRAJ's time range take its first or last pose (default: an error).
        #[arg(long)]
        clamp: bool,
        /// Point columns.
        #[command(flatten)]
        points_args: PointArgs,
        /// Quaternion columns (of TRAJ).
        #[command(flatten)]
        quat: QuatArgs,
        /// Pose columns (of TRAJ).
        #[command(flatten)]
        pose_args: PoseArgs,
        /// The output.
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Benchmark every batch kernel against glam, the scalar core and a memory copy; print a
    /// summary with the performance goals checked, write dashboard JSON and an SVG roofline.
    #[command(after_help = "Example:\n  rigid bench\n  rigid bench --quick\n  \
                            rigid bench --full --json bench.json --table\n  \
                            rigid bench --sizes 8192,1000000 --filter so3_exp --json bench.json\n  \
                            rigid bench --quick --json gab.json --format gab --plot roofline.svg\n  \
                            rigid bench --threads 1 --filter '*/rigid/f32/*'\n\n\
                            Entries are named <op>/<impl>/<dtype>/n=<N> (impl rigid, glam, scalar, \
                            copy). Default sizes 8192,8000000 (one in cache, one memory-bound; a \
                            few minutes), scalar entries only up to n = 1000000; --full: sizes \
                            8192,1000000,50000000 and every entry (about half an hour on 2 cores); \
                            --quick: 1024,16384,131072 (seconds). The row-wise commands run end to \
                            end as entries of their own (cli_transform, cli_convert, \
                            cli_compose, cli_relative, cli_accumulate over IPC; cli_transform and \
                            cli_convert over Parquet: each command over a generated f32 point or \
                            pose file of 8192 and 2M rows in a temporary directory, outputs \
                            fsynced), against cp of the same file \
                            (IPC) or arrow-rs parquet's own decode + encode (Parquet); their goal is \
                            half the baseline's throughput from 1M rows on. stdout gets the summary (per op: \
                            rigid's ns per element, rigid/copy, glam/rigid, the goals met), with \
                            --table the whole table before it; progress goes to stderr when it is a \
                            terminal. The copy is timed half before and half after each op's other \
                            entries; when the halves disagree it is marked unstable and no ratio to \
                            it is given. --format bmf (Bencher Metric Format: ns_per_element and \
                            throughput with value/lower_value/upper_value) writes FILE and the \
                            metadata (git revision, CPU, threads, rustc) to FILE.meta.json; \
                            --format gab writes the github-action-benchmark array with the \
                            metadata in `extra`. Build with --release for meaningful figures.")]
    Bench {
        /// Element counts, comma-separated (suffixes k, Ki, M, Mi).
        #[arg(long, value_name = "N,N,…")]
        sizes: Option<String>,
        /// Only entries whose name contains one of these comma-separated patterns (`*` globs).
        #[arg(long, value_name = "PATTERN")]
        filter: Option<String>,
        /// Write the results as JSON to FILE.
        #[arg(long, value_name = "FILE")]
        json: Option<String>,
        /// The JSON format: bmf or gab.
        #[arg(long, default_value = "bmf")]
        format: String,
        /// A few small sizes and repetitions (seconds in all).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The whole matrix: sizes 8192,1000000,50000000 and the scalar entries at every size.
        #[arg(long)]
        full: bool,
        /// Print the whole table of entries before the summary.
        #[arg(long)]
        table: bool,
        /// Draw throughput against n per op as an SVG file.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<String>,
    },
    /// The main job: generate millions of points and poses, run transform, convert and
    /// average through files, and report what it did and how fast.
    #[command(
        after_help = "Example:\n  cargo run --release -p rigid-cli -- demo\n  \
                            rigid demo --points-n 10000000 --keep"
    )]
    Demo {
        /// Number of points.
        #[arg(long, default_value_t = 5_000_000)]
        points_n: u64,
        /// Number of rotations (also converted and averaged).
        #[arg(long, default_value_t = 2_000_000)]
        rotations_n: u64,
        /// Number of poses of the trajectory (the point cloud's frames).
        #[arg(long, default_value_t = 1000)]
        poses_n: u64,
        /// Work in this folder instead of a fresh temporary one (kept afterwards).
        #[arg(long)]
        dir: Option<std::path::PathBuf>,
        /// Keep the temporary folder.
        #[arg(long)]
        keep: bool,
    },
}

impl Command {
    /// The output a command writes and its `--format`, for the commands that write one
    /// (`demo` names its own files, `inspect`, `validate` and `bench` print text).
    #[must_use]
    pub fn output(&self) -> Option<(&str, Option<OutFormatArg>)> {
        match self {
            Command::Compose { output, opts, .. }
            | Command::Invert { output, opts, .. }
            | Command::Relative { output, opts, .. }
            | Command::Accumulate { output, opts, .. } => Some((output, opts.out.format)),
            Command::Convert { output, out, .. }
            | Command::Transform { output, out, .. }
            | Command::Integrate { output, out, .. }
            | Command::Average { output, out, .. }
            | Command::Generate { output, out, .. }
            | Command::Align { output, out, .. }
            | Command::Deskew { output, out, .. } => Some((output, out.format)),
            Command::Inspect { .. }
            | Command::Validate { .. }
            | Command::Bench { .. }
            | Command::Demo { .. } => None,
        }
    }

    /// The input whose rows a row-wise command maps to its output (a directory input makes a
    /// directory output), for the commands that write one row per input row.
    #[must_use]
    pub fn row_input(&self) -> Option<&str> {
        match self {
            Command::Compose { a: input, .. }
            | Command::Invert { input, .. }
            | Command::Relative { input, .. }
            | Command::Accumulate { input, .. }
            | Command::Convert { input, .. }
            | Command::Transform { input, .. }
            | Command::Integrate { input, .. }
            | Command::Deskew { scan: input, .. } => Some(input),
            _ => None,
        }
    }
}
