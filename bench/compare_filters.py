"""veer's filters side by side with FilterPy's.

Runs FilterPy's KalmanFilter and UnscentedKalmanFilter (Merwe scaled sigma points) and
veer's (`examples/cv_kalman.rs`, `examples/paper_ukf.rs`) on the same inputs, and prints
a markdown table: the largest relative difference of the estimates and the time per
predict+update step of each. Run through `bench/filters.sh`, which makes the venv.
"""
import math
import subprocess
import sys
import time

import numpy as np
from filterpy.kalman import KalmanFilter, MerweScaledSigmaPoints, UnscentedKalmanFilter

ROOT = sys.argv[1] if len(sys.argv) > 1 else "."
EXAMPLES = f"{ROOT}/target/release/examples"


def rel_diff(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def run_veer(example, args, csv):
    out = subprocess.run([f"{EXAMPLES}/{example}", *args], input=csv, capture_output=True,
                         text=True, check=True)
    ns = float(out.stderr.strip().split("ns_per_step=")[1])
    rows = [list(map(float, l.split(","))) for l in out.stdout.strip().splitlines()[1:]]
    return np.array(rows), ns


def cv_track(n, rng):
    t = np.arange(n, dtype=float) * 1.0
    x = 12.0 - 0.2 * t + rng.normal(0, 0.01, n)
    y = -1.5 + 0.05 * t + rng.normal(0, 0.01, n)
    return t, x, y


def filterpy_cv(t, x, y, q, r, pv):
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x = np.array([x[0], y[0], 0.0, 0.0])
    kf.P = np.diag([r, r, pv, pv])
    kf.H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
    kf.R = np.eye(2) * r
    out = [kf.x.copy()]
    start = time.perf_counter()
    for i in range(1, len(t)):
        dt = t[i] - t[i - 1]
        # veer's model (SPEC §3.1, dt ≤ 1 s): white acceleration, B = [dt²/2; dt].
        kf.F = np.array([[1.0, 0, dt, 0], [0, 1.0, 0, dt], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])
        b = np.array([[dt * dt / 2, 0], [0, dt * dt / 2], [dt, 0], [0, dt]])
        kf.Q = b @ b.T * q
        kf.predict()
        kf.update(np.array([x[i], y[i]]))
        out.append(kf.x.copy())
    ns = (time.perf_counter() - start) * 1e9 / (len(t) - 1)
    return np.array(out), ns


def eq32_series(n, rng):
    xs, ys, x = [], [], 1.0
    for k in range(n):
        x = 0.2 * x + 0.01 * x * x + 8.0 * math.cos(1.2 * (k + 1)) + rng.normal(0, math.sqrt(10.0))
        xs.append(x)
        ys.append(x * x + rng.normal(0, 0.1))
    return np.array(ys)


def filterpy_ukf(ys, alpha, beta, kappa):
    k_now = [0]

    def fx(x, dt):
        return np.array([0.2 * x[0] + 0.01 * x[0] ** 2 + 8.0 * math.cos(1.2 * (k_now[0] + 1))])

    def hx(x):
        return np.array([x[0] ** 2])

    points = MerweScaledSigmaPoints(n=1, alpha=alpha, beta=beta, kappa=kappa)
    ukf = UnscentedKalmanFilter(dim_x=1, dim_z=1, dt=1.0, fx=fx, hx=hx, points=points)
    ukf.x = np.array([0.5])
    ukf.P = np.array([[1000.0]])
    ukf.Q = np.array([[10.0]])
    ukf.R = np.array([[0.01]])
    out = []
    start = time.perf_counter()
    for k, y in enumerate(ys):
        k_now[0] = k
        ukf.predict()
        ukf.update(np.array([y]))
        out.append(ukf.x[0])
    ns = (time.perf_counter() - start) * 1e9 / len(ys)
    return np.array(out), ns


def main():
    rng = np.random.default_rng(2026)
    print("| filter | input | steps | max relative difference | FilterPy ns/step | veer ns/step | speed-up |")
    print("|---|---|---|---|---|---|---|")
    t, x, y = cv_track(5000, rng)
    q, r, pv = 1e-4, 1e-4, 4.0
    ours, ns_veer = run_veer("cv_kalman", ["--q", str(q), "--r", str(r), "--pv", str(pv)],
                             "t,x,y\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n" for a, b, c in zip(t, x, y)))
    theirs, ns_py = filterpy_cv(t, x, y, q, r, pv)
    d = rel_diff(ours[:, 1:], theirs)
    print(f"| Kalman (constant velocity) | track, 1 s steps | {len(t) - 1} | {d:.2e} | {ns_py:.0f} | {ns_veer:.0f} | {ns_py / ns_veer:.0f}× |")
    ys = eq32_series(5000, rng)
    csv = "k,y\n" + "".join(f"{k},{float(v)!r}\n" for k, v in enumerate(ys))
    for alpha, beta, kappa in [(1.0, 2.0, 0.0), (0.5, 2.0, 0.0), (1.0, 0.0, 2.0)]:
        ours, ns_veer = run_veer("paper_ukf", ["--alpha", str(alpha), "--beta", str(beta),
                                               "--kappa", str(kappa)], csv)
        theirs, ns_py = filterpy_ukf(ys, alpha, beta, kappa)
        d = rel_diff(ours[:, 1], theirs)
        print(f"| UKF (Merwe α={alpha}, β={beta}, κ={kappa}) | eq. 32 | {len(ys)} | {d:.2e} | {ns_py:.0f} | {ns_veer:.0f} | {ns_py / ns_veer:.0f}× |")


if __name__ == "__main__":
    main()
