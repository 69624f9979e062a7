#!/usr/bin/env python3
"""rotrax convert against a live, independent peer: scipy.spatial.transform.Rotation.

Draws seeded random rotations (plus rotations at pi, near identity and at gimbal lock), converts
them with `rotrax convert` to every output format, and compares with scipy (Debian
python3-scipy). Quaternions are compared up to sign, Euler angles through their matrices at
gimbal lock (scipy's angles there are only accurate to ~1e-8) and as angles elsewhere.
usage: peer_scipy_convert.py ROTRAX [COUNT] [SEED]
"""
import subprocess
import sys
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

warnings.filterwarnings("ignore", message="Gimbal lock detected")

SEQS = ["xyx", "xyz", "xzx", "xzy", "yxy", "yxz", "yzx", "yzy", "zxy", "zxz", "zyx", "zyz"]


def run(rotrax, fmt_from, fmt_to, rows):
    text = "\n".join(",".join(repr(float(v)) for v in row) for row in rows) + "\n"
    out = subprocess.run([rotrax, "convert", "--from", fmt_from, "--to", fmt_to],
                         input=text, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        sys.exit(f"rotrax convert --from {fmt_from} --to {fmt_to} failed: {out.stderr}")
    return np.array([[float(v) for v in line.split(",")] for line in out.stdout.splitlines()])


def main():
    rotrax = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 300
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 20261212
    rng = np.random.default_rng(seed)
    quats_xyzw = Rotation.random(count, random_state=seed).as_quat()
    special = [
        [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],      # identity, pi about x, y, z
        [np.sin(5e-10), 0, 0, np.cos(5e-10)],                        # 1e-9 rad
        [0.5, 0.5, 0.5, -0.5], [1e-12, 0.6, 0.8, 1e-12],              # w < 0, w ~ 0
    ]
    quats_xyzw = np.vstack([quats_xyzw, special])
    quats_xyzw /= np.linalg.norm(quats_xyzw, axis=1)[:, None]
    rot = Rotation.from_quat(quats_xyzw)
    quat_wxyz = quats_xyzw[:, [3, 0, 1, 2]]
    failures = []

    def check(name, got, want, tol):
        err = np.max(np.abs(got - want))
        print(f"{name:32s} max |rotrax - scipy| = {err:.3e} (tol {tol:g})")
        if not err <= tol:
            failures.append(name)

    # quaternion -> matrix, rotvec
    check("quat->matrix", run(rotrax, "quat", "matrix", quat_wxyz), rot.as_matrix().reshape(-1, 9), 1e-15)
    rv = run(rotrax, "quat", "rotvec", quat_wxyz)
    check("quat->rotvec (as matrix)", Rotation.from_rotvec(rv).as_matrix(), rot.as_matrix(), 1e-14)
    # matrix -> quaternion (up to sign; rotrax gives w >= 0)
    q = run(rotrax, "matrix", "quat", rot.as_matrix().reshape(-1, 9))
    sign = np.sign(np.sum(q * quat_wxyz, axis=1))[:, None]
    check("matrix->quat (up to sign)", q * sign, quat_wxyz, 1e-15)

    for lower in SEQS:
        for seq in (lower, lower.upper()):
            ang = run(rotrax, "quat", f"euler:{seq}", quat_wxyz)
            ref = rot.as_euler(seq)
            rebuilt = Rotation.from_euler(seq, ang).as_matrix()
            mid = ang[:, 1]
            proper = seq[0].lower() == seq[2].lower()
            lock = (np.abs(mid) < 1e-6) | (np.abs(mid - np.pi) < 1e-6) if proper else \
                (np.abs(np.abs(mid) - np.pi / 2) < 1e-6)
            check(f"quat->euler:{seq} (matrix)", rebuilt[~lock], rot.as_matrix()[~lock], 1e-14)
            # At lock a3 is set to 0 (as scipy does), which leaves an error of the order of the
            # distance from exact lock (here <= 1e-9 rad): scipy's own lock threshold is 1e-7.
            if lock.any():
                check(f"quat->euler:{seq} at lock (matrix)", rebuilt[lock], rot.as_matrix()[lock], 1e-7)
            # a1 and a3 are only defined mod 2 pi at +-pi: compare wrapped differences
            diff = np.angle(np.exp(1j * (ang[~lock] - ref[~lock])))
            check(f"quat->euler:{seq} (angles)", diff, np.zeros_like(diff), 1e-12)
            # and back: euler -> quaternion from random angles inside scipy's ranges
            a = rng.uniform(-np.pi, np.pi, size=(50, 3))
            a[:, 1] = rng.uniform(0, np.pi, 50) if proper else rng.uniform(-np.pi / 2, np.pi / 2, 50)
            q = run(rotrax, f"euler:{seq}", "quat", a)
            want = Rotation.from_euler(seq, a).as_quat()[:, [3, 0, 1, 2]]
            sign = np.sign(np.sum(q * want, axis=1))[:, None]
            check(f"euler:{seq}->quat (up to sign)", q * sign, want, 2e-15)

    print(f"{len(failures)} failed" if failures else "all checks agree with scipy")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
