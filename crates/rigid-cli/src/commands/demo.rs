//! `rigid demo`: the main job. Generates millions of points, poses and rotations in a temporary
//! folder, runs transform, convert and average over them through files, and reports what it
//! did and how fast.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::{Kind, Rep};
use crate::commands::generate::{self, Spec};
use crate::commands::{average, convert, trajectory, transform};
use crate::common::{CliError, Ctx, Res, print_line};

struct Step<'a> {
    dir: &'a Path,
    total: f64,
}

impl Step<'_> {
    fn path(&self, name: &str) -> String {
        self.dir.join(name).to_string_lossy().into_owned()
    }

    fn run(
        &mut self,
        what: &str,
        input: &[&str],
        rows: u64,
        f: impl FnOnce() -> Res<u64>,
    ) -> Res<()> {
        let start = Instant::now();
        let n = f()?;
        let s = start.elapsed().as_secs_f64();
        self.total += s;
        let bytes: u64 = input
            .iter()
            .filter_map(|p| std::fs::metadata(p).ok())
            .map(|m| m.len())
            .sum();
        let rows = rows.max(n);
        let rate = if bytes > 0 {
            format!("{:>7.0} MB/s", bytes as f64 / s / 1e6)
        } else {
            String::new()
        };
        print_line(format!(
            "  {what:<60} {rows:>9} rows {s:>7.3} s {:>7.1} Mrows/s {rate}",
            rows as f64 / s / 1e6,
        ))
    }
}

fn size(p: &str) -> String {
    std::fs::metadata(p).map_or_else(
        |_| "?".into(),
        |m| format!("{:.1} MB", m.len() as f64 / 1e6),
    )
}

/// `rigid demo`.
pub fn demo(
    ctx: &Ctx,
    points_n: u64,
    rotations_n: u64,
    poses_n: u64,
    dir: Option<PathBuf>,
    keep: bool,
) -> Res<()> {
    let (dir, temp) = match dir {
        Some(d) => (d, false),
        None => {
            let d = std::env::temp_dir().join(format!("rigid-demo-{}", std::process::id()));
            (d, true)
        }
    };
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::data(format!("{}: cannot create: {e}", dir.display())))?;
    let quiet = Ctx {
        quiet: true,
        ..ctx.clone()
    };
    let result = run(
        &quiet,
        &dir,
        points_n.max(1),
        rotations_n.max(1),
        poses_n.max(1),
    );
    if temp && !keep {
        let _ = std::fs::remove_dir_all(&dir);
        result
    } else {
        result.and_then(|()| print_line(format!("files kept in {}", dir.display())))
    }
}

fn run(ctx: &Ctx, dir: &Path, np: u64, nr: u64, nposes: u64) -> Res<()> {
    let threads = rayon::current_num_threads();
    print_line(format!(
        "rigid demo: {np} points, {nposes} poses, {nr} rotations in {} ({threads} threads)",
        dir.display()
    ))?;
    let mut st = Step { dir, total: 0.0 };
    let cloud = st.path("cloud.arrow");
    let traj = st.path("trajectory.arrow");
    let rots = st.path("rotations.arrow");
    let spec_of = |kind, n, f32, groups, seed| Spec {
        kind,
        n,
        seed,
        f32,
        batch_size: 1 << 17,
        groups,
    };
    print_line("generate:")?;
    let spec = spec_of(
        Kind::Points,
        np,
        true,
        nposes.min(u64::from(u32::MAX)) as u32,
        1,
    );
    st.run(
        "points (lidar-like, Float32, 1% missing as NaN)",
        &[],
        np,
        || generate::generate(ctx, &cloud, &spec),
    )?;
    let spec = spec_of(Kind::Poses, nposes, false, 1, 2);
    st.run("poses (a smooth trajectory, Float64)", &[], nposes, || {
        generate::generate(ctx, &traj, &spec)
    })?;
    let spec = spec_of(Kind::Rotations, nr, false, 100, 3);
    st.run("rotations (100 groups, noisy, Float64)", &[], nr, || {
        generate::generate(ctx, &rots, &spec)
    })?;
    print_line(format!(
        "  sizes: cloud {}, trajectory {}, rotations {}",
        size(&cloud),
        size(&traj),
        size(&rots)
    ))?;
    st.total = 0.0;
    print_line("run (each step reads its input file and writes its output file):")?;
    let moved = st.path("cloud-moved.arrow");
    st.run("transform cloud by one pose", &[&cloud], np, || {
        transform::transform(
            ctx,
            &cloud,
            &moved,
            Some("1,2,3,0.9238795,0,0,0.3826834"),
            None,
            false,
        )
    })?;
    let world = st.path("cloud-world.arrow");
    st.run(
        "transform cloud by its frame's pose (--poses --index frame)",
        &[&cloud, &traj],
        np,
        || transform::transform(ctx, &cloud, &world, None, Some((&traj, "frame")), false),
    )?;
    let back = st.path("cloud-body.arrow");
    st.run("transform back (--inverse)", &[&world, &traj], np, || {
        transform::transform(ctx, &world, &back, None, Some((&traj, "frame")), true)
    })?;
    let mats = st.path("matrices.arrow");
    st.run("convert rotations quat -> matrix", &[&rots], nr, || {
        convert::convert(ctx, &rots, &mats, Some(Rep::Matrix), None)
    })?;
    let rv = st.path("rotvecs.arrow");
    st.run("convert matrix -> rotvec", &[&mats], nr, || {
        convert::convert(ctx, &mats, &rv, Some(Rep::Rotvec), None)
    })?;
    let eul = st.path("euler.arrow");
    st.run("convert rotvec -> euler-zyx", &[&rv], nr, || {
        convert::convert(ctx, &rv, &eul, Some(Rep::EulerZyx), None)
    })?;
    let twists = st.path("twists.arrow");
    st.run("convert poses -> twist", &[&traj], nposes, || {
        convert::convert(ctx, &traj, &twists, Some(Rep::Twist), None)
    })?;
    let steps = st.path("steps.arrow");
    st.run("relative (trajectory steps)", &[&traj], nposes, || {
        trajectory::trajectory(ctx, &traj, &steps, false)
    })?;
    let avg = st.path("averages.arrow");
    let opts = average::Options {
        group: Some("group".into()),
        ..average::Options::default()
    };
    st.run(
        "average rotations per group (geodesic)",
        &[&rots],
        nr,
        || average::average(ctx, &rots, &avg, &opts).map(|(r, _, _)| r),
    )?;
    let avg_all = st.path("average.arrow");
    let opts = average::Options {
        chordal: true,
        ..average::Options::default()
    };
    st.run("average all rotations (chordal)", &[&rots], nr, || {
        average::average(ctx, &rots, &avg_all, &opts).map(|(r, _, _)| r)
    })?;
    print_line(format!("total {:.2} s for the steps above", st.total))?;
    // A check: the back-transformed cloud is the cloud again (to rounding).
    let err = max_diff(&cloud, &back)?;
    print_line(format!(
        "check: max |cloud - inverse(transform(cloud))| = {err:.2e} m (Float32)"
    ))
}

/// Largest coordinate difference between the x, y, z columns of two point files (NaN = NaN).
fn max_diff(a: &str, b: &str) -> Res<f64> {
    use rigid_arrow::{FloatBufs, NullPolicy, RecognizeOptions, Role, find_role};
    let mut ra = rigid_arrow::Reader::open(a)?;
    let mut rb = rigid_arrow::Reader::open(b)?;
    let opts = RecognizeOptions::default();
    let ca = find_role(&ra.schema(), a, Role::Points, &opts)?;
    let cb = find_role(&rb.schema(), b, Role::Points, &opts)?;
    let mut worst = 0.0f64;
    let (mut s1, mut s2) = (FloatBufs::new(), FloatBufs::new());
    while let (Some(x), Some(y)) = (ra.next_batch()?, rb.next_batch()?) {
        let u = crate::common::slices_to_f64(&ca.read(
            &x.batch,
            x.first_row,
            NullPolicy::Error,
            &mut s1,
        )?);
        let v = crate::common::slices_to_f64(&cb.read(
            &y.batch,
            y.first_row,
            NullPolicy::Error,
            &mut s2,
        )?);
        for (p, q) in u.iter().zip(&v) {
            for (s, t) in p.iter().zip(q) {
                if !(s.is_nan() && t.is_nan()) {
                    worst = worst.max((s - t).abs());
                }
            }
        }
    }
    Ok(worst)
}
