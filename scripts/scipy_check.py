#!/usr/bin/env python3
"""Differential check of the `rigid` command against scipy's `Rotation`, on hard inputs.

Usage: scipy_check.py RIGID_BINARY WORK_DIR

Writes Arrow files with pyarrow (Float64 and Float32), runs `rigid convert`, `compose`,
`transform` and `average` on them, and compares every output row with scipy. Inputs are chosen
to be hard: θ = 0, 1e-12, 1e-8, 1e-4, π − 1e-7, π − 1e-12, π, random; quaternions scaled by
1e-3 … 1e3 and sign-flipped; matrices at and near gimbal lock (pitch = ±π/2 ± δ).

Comparisons are between rotations (geodesic angle between the two), not components, where the
representation has a legitimate ambiguity (q ≡ −q; ω ≡ −ω at θ = π; roll/yaw at gimbal lock).
Prints one line per check with the worst error, and exits 1 if any exceeds its bound.
"""

import subprocess
import sys
from pathlib import Path

import warnings

import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

# scipy warns when it meets gimbal lock; the check handles it (compares rotations there).
warnings.filterwarnings("ignore", message="Gimbal lock detected")

RIGID = sys.argv[1]
WORK = Path(sys.argv[2])
WORK.mkdir(parents=True, exist_ok=True)
RNG = np.random.default_rng(0x5C1_F00D)
FAILED = []

# Bounds: f64 a few hundred ulps of 1 rad; f32 a few ulps of float32.
TOL = {"f64": 1e-12, "f32": 2e-6}


def write(name, cols, dtype):
    path = WORK / f"{name}.arrow"
    arrays = {k: pa.array(np.asarray(v, dtype=dtype)) for k, v in cols.items()}
    table = pa.table(arrays)
    with ipc.new_file(str(path), table.schema) as w:
        w.write_table(table)
    return path


def read(path):
    with pa.memory_map(str(path)) as src:
        t = ipc.open_file(src).read_all()
    return {n: t.column(n).to_numpy().astype(np.float64) for n in t.column_names}


def run(*args):
    r = subprocess.run([RIGID, *map(str, args), "--quiet"], capture_output=True, text=True)
    if r.returncode != 0:
        FAILED.append(f"rigid {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr.strip()}")
        return False
    return True


def quats_of(cols):
    """The (w, x, y, z) columns of a table read by `read`, as an n×4 array."""
    return np.stack([cols["qw"], cols["qx"], cols["qy"], cols["qz"]], axis=1)


def report(what, err, tol):
    ok = bool(np.all(np.isfinite(err))) and float(np.max(err, initial=0.0)) <= tol
    worst = float(np.max(err, initial=0.0))
    print(f"{'ok  ' if ok else 'FAIL'} {what:<46} worst {worst:.3e} (bound {tol:.0e}, {len(err)} rows)")
    if not ok:
        FAILED.append(what)


def angle_between(ra, rb):
    """Geodesic angle between two stacks of rotations (radians), accurate near 0."""
    d = (ra.inv() * rb).as_quat()  # xyzw
    return 2.0 * np.arctan2(np.linalg.norm(d[:, :3], axis=1), np.abs(d[:, 3]))


def hard_rotvecs():
    """Rotation vectors at the singular spots of exp/log, plus random ones."""
    thetas = [0.0, 1e-12, 1e-8, 1e-4, 0.5, 1.0, np.pi / 2, 3.0, np.pi - 1e-4, np.pi - 1e-7,
              np.pi - 1e-12, np.pi]
    axes = [np.array(a, dtype=float) for a in
            [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, 0, -1), (1, 1, 1), (1e-9, 1, 0)]]
    axes += list(RNG.normal(size=(6, 3)))
    out = [t * a / np.linalg.norm(a) for t in thetas for a in axes]
    r = RNG.normal(size=(500, 3))
    r = r / np.linalg.norm(r, axis=1)[:, None] * RNG.uniform(0, np.pi, size=(500, 1))
    return np.vstack([np.array(out), r])


def hard_quats():
    """Unit quaternions (w, x, y, z) from hard rotations, some scaled or flipped."""
    q = Rotation.from_rotvec(hard_rotvecs()).as_quat(scalar_first=True)
    scale = RNG.choice([1.0, -1.0, 1e-3, -7.5, 1e3], size=(len(q), 1))
    return q * scale, q


def gimbal_matrices():
    """Rotation matrices at and near pitch = ±π/2, and random ones."""
    eps = [0.0, 1e-15, 1e-12, 1e-9, 1e-7, 1e-6, 1e-4]
    e = []
    for s in (1.0, -1.0):
        for d in eps:
            for roll, yaw in RNG.uniform(-np.pi, np.pi, size=(4, 2)):
                e.append((yaw, s * (np.pi / 2 - d), roll))
    e = np.array(e)
    m = Rotation.from_euler("ZYX", e).as_matrix()
    rnd = Rotation.random(300, rng=RNG).as_matrix()
    return np.vstack([m, rnd])


def check_convert(dt):
    dtype = np.float64 if dt == "f64" else np.float32
    tol = TOL[dt]

    # rotation vector -> quaternion and -> matrix
    rv = hard_rotvecs()
    src = write(f"rv_{dt}", {"rx": rv[:, 0], "ry": rv[:, 1], "rz": rv[:, 2]}, dtype)
    ref = Rotation.from_rotvec(rv.astype(dtype).astype(np.float64))
    if run("convert", src, WORK / f"rv_q_{dt}.arrow", "--to", "quat"):
        o = read(WORK / f"rv_q_{dt}.arrow")
        q = quats_of(o)
        report(f"{dt} rotvec->quat vs from_rotvec", angle_between(ref, Rotation.from_quat(q, scalar_first=True)), tol)
        report(f"{dt} rotvec->quat unit norm", np.abs(np.linalg.norm(q, axis=1) - 1.0), tol)
    if run("convert", src, WORK / f"rv_m_{dt}.arrow", "--to", "matrix"):
        o = read(WORK / f"rv_m_{dt}.arrow")
        m = np.stack([o[f"r{i}{j}"] for i in range(3) for j in range(3)], axis=1).reshape(-1, 3, 3)
        report(f"{dt} rotvec->matrix vs as_matrix", np.abs(m - ref.as_matrix()).max(axis=(1, 2)), tol)

    # quaternion (non-unit, flipped) -> rotation vector, matrix, Euler
    qs, qu = hard_quats()
    src = write(f"q_{dt}", {"qw": qs[:, 0], "qx": qs[:, 1], "qy": qs[:, 2], "qz": qs[:, 3]}, dtype)
    ref = Rotation.from_quat(qs.astype(dtype).astype(np.float64), scalar_first=True)
    if run("convert", src, WORK / f"q_rv_{dt}.arrow", "--to", "rotvec"):
        o = read(WORK / f"q_rv_{dt}.arrow")
        w = np.stack([o["rx"], o["ry"], o["rz"]], axis=1)
        th = np.linalg.norm(w, axis=1)
        report(f"{dt} quat->rotvec vs as_rotvec (as rotations)", angle_between(ref, Rotation.from_rotvec(w)), tol)
        report(f"{dt} quat->rotvec angle vs scipy's", np.abs(th - ref.magnitude()), tol)
        away = ref.magnitude() < np.pi - 1e-3  # away from π the vector itself is unique
        report(f"{dt} quat->rotvec components (θ < π − 1e-3)", np.abs(w - ref.as_rotvec())[away].max(axis=1), tol * np.pi)
    if run("convert", src, WORK / f"q_m_{dt}.arrow", "--to", "matrix"):
        o = read(WORK / f"q_m_{dt}.arrow")
        m = np.stack([o[f"r{i}{j}"] for i in range(3) for j in range(3)], axis=1).reshape(-1, 3, 3)
        report(f"{dt} quat->matrix vs as_matrix", np.abs(m - ref.as_matrix()).max(axis=(1, 2)), tol)

    # matrix -> quaternion, rotation vector, Euler Z-Y-X (gimbal lock included)
    mats = gimbal_matrices()
    cols = {f"r{i}{j}": mats[:, i, j] for i in range(3) for j in range(3)}
    src = write(f"m_{dt}", cols, dtype)
    # What the file holds (f32 rounds the entries: scipy projects that onto SO(3) too).
    ref = Rotation.from_matrix(mats.astype(dtype).astype(np.float64))
    if run("convert", src, WORK / f"m_q_{dt}.arrow", "--to", "quat"):
        o = read(WORK / f"m_q_{dt}.arrow")
        q = quats_of(o)
        report(f"{dt} matrix->quat vs from_matrix", angle_between(ref, Rotation.from_quat(q, scalar_first=True)), tol)
    if run("convert", src, WORK / f"m_e_{dt}.arrow", "--to", "euler-zyx"):
        o = read(WORK / f"m_e_{dt}.arrow")
        e = np.stack([o["yaw"], o["pitch"], o["roll"]], axis=1)
        back = Rotation.from_euler("ZYX", e)
        report(f"{dt} matrix->euler-zyx reproduces R (gimbal incl.)", angle_between(ref, back), 4 * tol)
        se = ref.as_euler("ZYX")
        # Away from scipy's own gimbal band (|cos pitch| small) the angles are unique.
        far = np.abs(np.cos(se[:, 1])) > 1e-3
        report(f"{dt} matrix->euler-zyx angles vs as_euler('ZYX')", np.abs(e - se)[far].max(axis=1), 8 * tol)
        report(f"{dt} euler pitch in [-pi/2, pi/2]", np.maximum(np.abs(e[:, 1]) - np.pi / 2, 0.0), tol)

    # Euler Z-Y-X -> quaternion
    e = np.column_stack([RNG.uniform(-np.pi, np.pi, 400), RNG.uniform(-np.pi / 2, np.pi / 2, 400), RNG.uniform(-np.pi, np.pi, 400)])
    src = write(f"e_{dt}", {"roll": e[:, 0], "pitch": e[:, 1], "yaw": e[:, 2]}, dtype)
    e = e.astype(dtype).astype(np.float64)
    ref = Rotation.from_euler("ZYX", e[:, ::-1])
    if run("convert", src, WORK / f"e_q_{dt}.arrow", "--to", "quat"):
        o = read(WORK / f"e_q_{dt}.arrow")
        q = quats_of(o)
        report(f"{dt} euler-zyx->quat vs from_euler('ZYX')", angle_between(ref, Rotation.from_quat(q, scalar_first=True)), tol)


def check_compose_transform(dt):
    dtype = np.float64 if dt == "f64" else np.float32
    tol = TOL[dt]
    qb = Rotation.from_rotvec(hard_rotvecs())
    n = len(qb)
    qa = Rotation.random(n, rng=RNG)
    ta = RNG.normal(size=(n, 3)) * 10
    tb = RNG.normal(size=(n, 3)) * 10

    def pose_file(name, t, r):
        q = r.as_quat(scalar_first=True)
        return write(name, {"tx": t[:, 0], "ty": t[:, 1], "tz": t[:, 2], "qw": q[:, 0], "qx": q[:, 1], "qy": q[:, 2], "qz": q[:, 3]}, dtype)

    a = pose_file(f"pa_{dt}", ta, qa)
    b = pose_file(f"pb_{dt}", tb, qb)
    # What the files hold (f32 rounds the inputs).
    ia, ib = read(a), read(b)
    ra = Rotation.from_quat(quats_of(ia), scalar_first=True)
    rb = Rotation.from_quat(quats_of(ib), scalar_first=True)
    pa_ = np.stack([ia["tx"], ia["ty"], ia["tz"]], axis=1)
    pb_ = np.stack([ib["tx"], ib["ty"], ib["tz"]], axis=1)
    if run("compose", a, b, WORK / f"pab_{dt}.arrow"):
        o = read(WORK / f"pab_{dt}.arrow")
        r = Rotation.from_quat(quats_of(o), scalar_first=True)
        t = np.stack([o["tx"], o["ty"], o["tz"]], axis=1)
        report(f"{dt} compose rotation vs scipy product", angle_between(ra * rb, r), tol)
        scale = np.maximum(1.0, np.linalg.norm(pa_, axis=1) + np.linalg.norm(pb_, axis=1))
        report(f"{dt} compose translation (relative)", np.linalg.norm(t - (ra.apply(pb_) + pa_), axis=1) / scale, tol)
    if run("invert", a, WORK / f"pinv_{dt}.arrow"):
        o = read(WORK / f"pinv_{dt}.arrow")
        r = Rotation.from_quat(quats_of(o), scalar_first=True)
        t = np.stack([o["tx"], o["ty"], o["tz"]], axis=1)
        report(f"{dt} invert rotation vs inv()", angle_between(ra.inv(), r), tol)
        scale = np.maximum(1.0, np.linalg.norm(pa_, axis=1))
        report(f"{dt} invert translation (relative)", np.linalg.norm(t + ra.inv().apply(pa_), axis=1) / scale, tol)

    # One pose applied to many points.
    pts = RNG.normal(size=(10_007, 3)) * 100
    src = write(f"pts_{dt}", {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]}, dtype)
    g_t = np.array([1.5, -2.25, 3.0])
    g_r = Rotation.from_rotvec([0.3, -2.9, 0.7])
    q = g_r.as_quat(scalar_first=True)
    pose = ",".join(repr(float(v)) for v in [*g_t, *q])
    if run("transform", src, WORK / f"pts_t_{dt}.arrow", "--pose", pose):
        o = read(WORK / f"pts_t_{dt}.arrow")
        got = np.stack([o["x"], o["y"], o["z"]], axis=1)
        p = read(src)
        p = np.stack([p["x"], p["y"], p["z"]], axis=1)
        want = g_r.apply(p) + g_t
        scale = np.maximum(1.0, np.linalg.norm(p, axis=1))
        report(f"{dt} transform --pose vs apply + t (relative)", np.linalg.norm(got - want, axis=1) / scale, 4 * tol)


def twist_hat(z):
    """4×4 matrices of twists (v, ω), linear part first."""
    h = np.zeros((len(z), 4, 4))
    v, w = z[:, :3], z[:, 3:]
    h[:, 0, 1], h[:, 0, 2], h[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    h[:, 1, 0], h[:, 2, 0], h[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    h[:, :3, 3] = v
    return h


def check_se3(dt):
    dtype = np.float64 if dt == "f64" else np.float32
    tol = TOL[dt]
    w = hard_rotvecs()
    v = RNG.normal(size=w.shape) * RNG.choice([1e-3, 1.0, 50.0], size=(len(w), 1))
    z = np.hstack([v, w])
    names = ["vx", "vy", "vz", "wx", "wy", "wz"]
    src = write(f"tw_{dt}", {n: z[:, i] for i, n in enumerate(names)}, dtype)
    held = read(src)
    z = np.stack([held[n] for n in names], axis=1)
    g = np.array([expm(h) for h in twist_hat(z)])
    if run("convert", src, WORK / f"tw_p_{dt}.arrow", "--to", "pose"):
        o = read(WORK / f"tw_p_{dt}.arrow")
        r = Rotation.from_quat(quats_of(o), scalar_first=True)
        t = np.stack([o["tx"], o["ty"], o["tz"]], axis=1)
        report(f"{dt} twist->pose (SE3 exp) rotation vs expm", angle_between(Rotation.from_matrix(g[:, :3, :3]), r), tol)
        scale = np.maximum(1.0, np.linalg.norm(z[:, :3], axis=1))
        report(f"{dt} twist->pose (SE3 exp) translation vs expm", np.linalg.norm(t - g[:, :3, 3], axis=1) / scale, 4 * tol)
    # pose -> twist (SE3 log): exp of the result must give the pose back (log is unique but
    # for θ = π; there either sign of ω is right).
    rp = Rotation.from_matrix(g[:, :3, :3])
    q = rp.as_quat(scalar_first=True)
    p = g[:, :3, 3]
    cols = {"tx": p[:, 0], "ty": p[:, 1], "tz": p[:, 2], "qw": q[:, 0], "qx": q[:, 1], "qy": q[:, 2], "qz": q[:, 3]}
    src = write(f"pose_{dt}", cols, dtype)
    held = read(src)
    p = np.stack([held["tx"], held["ty"], held["tz"]], axis=1)
    rp = Rotation.from_quat(quats_of(held), scalar_first=True)
    if run("convert", src, WORK / f"pose_tw_{dt}.arrow", "--to", "twist"):
        o = read(WORK / f"pose_tw_{dt}.arrow")
        zz = np.stack([o[n] for n in names], axis=1)
        report(f"{dt} pose->twist (SE3 log) angle in [0, pi]", np.maximum(np.linalg.norm(zz[:, 3:], axis=1) - np.pi, 0.0), tol)
        gg = np.array([expm(h) for h in twist_hat(zz)])
        report(f"{dt} pose->twist: expm(log) rotation", angle_between(rp, Rotation.from_matrix(gg[:, :3, :3])), 4 * tol)
        # Near θ = π the translation through J⁻¹ is ill-conditioned (‖J⁻¹‖ ≈ 1/(π − θ)).
        scale = np.maximum(1.0, np.linalg.norm(p, axis=1))
        away = np.linalg.norm(zz[:, 3:], axis=1) < np.pi - 1e-3
        report(f"{dt} pose->twist: expm(log) translation (θ < π − 1e-3)", (np.linalg.norm(gg[:, :3, 3] - p, axis=1) / scale)[away], 8 * tol)


def check_average(dt):
    dtype = np.float64 if dt == "f64" else np.float32
    tol = TOL[dt]
    # Clustered groups of varied sizes and spreads, random weights, sign-flipped inputs.
    rows, gid, wts = [], [], []
    for g in range(40):
        centre = Rotation.random(rng=RNG)
        k = int(RNG.integers(1, 30))
        spread = [0.01, 0.3, 1.0][g % 3]
        noise = Rotation.from_rotvec(RNG.normal(size=(k, 3)) * spread)
        q = (centre * noise).as_quat(scalar_first=True)
        q *= RNG.choice([1.0, -1.0], size=(k, 1))
        rows.append(q)
        gid += [g] * k
        wts.append(RNG.uniform(0.1, 2.0, size=k))
    q = np.vstack(rows)
    w = np.concatenate(wts)
    gid = np.array(gid)
    perm = RNG.permutation(len(q))  # rows of a group need not be contiguous
    q, w, gid = q[perm], w[perm], gid[perm]
    path = WORK / f"avg_{dt}.arrow"
    table = pa.table({
        "group": pa.array(gid, type=pa.int64()),
        "qw": pa.array(q[:, 0].astype(dtype)), "qx": pa.array(q[:, 1].astype(dtype)),
        "qy": pa.array(q[:, 2].astype(dtype)), "qz": pa.array(q[:, 3].astype(dtype)),
        "weight": pa.array(w.astype(dtype)),
    })
    with ipc.new_file(str(path), table.schema) as wr:
        wr.write_table(table)
    qf = q.astype(dtype).astype(np.float64)
    wf = w.astype(dtype).astype(np.float64)
    if run("average", path, WORK / f"avg_c_{dt}.arrow", "--group", "group", "--weight", "weight", "--method", "chordal"):
        o = read(WORK / f"avg_c_{dt}.arrow")
        got = Rotation.from_quat(quats_of(o), scalar_first=True)
        keys = o["group"].astype(np.int64)
        want = Rotation.concatenate([
            Rotation.from_quat(qf[gid == k], scalar_first=True).mean(weights=wf[gid == k]) for k in keys
        ])
        report(f"{dt} average --method chordal vs Rotation.mean", angle_between(want, got), 10 * tol)
    if run("average", path, WORK / f"avg_g_{dt}.arrow", "--group", "group", "--weight", "weight"):
        o = read(WORK / f"avg_g_{dt}.arrow")
        keys = o["group"].astype(np.int64)
        got = Rotation.from_quat(quats_of(o), scalar_first=True)
        # The geodesic (Karcher) mean's defining property: the weighted mean of the error
        # rotation vectors log(avg⁻¹ qᵢ) vanishes.
        res = []
        for i, k in enumerate(keys):
            r = Rotation.from_quat(qf[gid == k], scalar_first=True)
            e = (got[i].inv() * r).as_rotvec()
            ww = wf[gid == k] / wf[gid == k].sum()
            res.append(np.linalg.norm((ww[:, None] * e).sum(axis=0)))
        report(f"{dt} average (geodesic) first-order condition", np.array(res), 10 * tol)


def main():
    for dt in ("f64", "f32"):
        check_convert(dt)
        check_compose_transform(dt)
        check_se3(dt)
        check_average(dt)
    if FAILED:
        print(f"{len(FAILED)} check(s) failed:")
        for f in FAILED:
            print("  " + f)
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
