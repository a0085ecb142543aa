"""Prediction accuracy benchmark: how tight the estimator's radii are, and whether they hold.

    python tools/prediction_accuracy.py [--noise 0.005] [--seeds 2] [--output DIR]

Feeds the TrackEstimator noisy 30 Hz measurements of repeating motions (the paper's
cylinder at 0.6 and 0.06 Hz, a back-and-forth track, a sharp-cornered loop, a 14 s loop, random sharp corners that
never repeat, stop-and-go)
and, every 0.5 s over the second half of each run, compares its prediction 0.03-1.53 s
ahead with the true motion: the share of samples inside the radius (coverage), the
largest error / radius, the median radius and the 99th-percentile error. It prints a
table and writes JSON to --output. It is a benchmark, not a test: nothing here asserts
(tests/predictive/test_estimator.py holds coverage).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from rmini_drake.predictive.estimator import EstimatorSpec, Track, TrackEstimator
from rmini_drake.scene.obstacle_motion import HarmonicMotion, WaypointMotion

RATE_HZ = 30.0


def _random_corners() -> WaypointMotion:
    """Straight runs at 0.3-1.2 m/s between random points of a 1 m box, turning sharply at each
    (seeded, 60 s long: no period to learn)."""
    rng = np.random.default_rng(7)
    points = rng.uniform([0.3, -0.5, 0.2], [1.3, 0.5, 1.0], size=(60, 3))
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(lengths / rng.uniform(0.3, 1.2, len(lengths)))])
    return WaypointMotion(points, times, False, 0.0)

LEADS_S = 0.03 + np.linspace(0.0, 1.5, 16)
MOTIONS = {
    "cylinder 0.6 Hz": (HarmonicMotion([1.0, 0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, 0.0), 40.0),
    "cylinder 0.06 Hz": (HarmonicMotion([1.0, 0, 0.5], [1, 0, 0], 0.7, 0.06, 0.0, 0.0), 80.0),
    "back-and-forth 6 s": (WaypointMotion([[0.55, 0.6, 0.75], [0.55, -0.6, 0.75], [0.55, 0.6, 0.75]],
                                          [0, 3, 6], True, 0.0), 40.0),
    "sharp-cornered loop 3.1 s": (WaypointMotion([[0.5, 0.5, 0.5], [0.8, -0.3, 0.5], [0.3, -0.2, 0.8],
                                                  [0.5, 0.5, 0.5]], [0, 1.2, 2.0, 3.1], True, 0.0), 40.0),
    "back-and-forth 14 s": (WaypointMotion([[0.55, 0.6, 0.75], [0.55, -0.6, 0.75], [0.55, 0.6, 0.75]],
                                           [0, 7, 14], True, 0.0), 40.0),
    "random corners (never repeats)": (_random_corners(), 40.0),
    "stop and go": (WaypointMotion([[1.2, 0.3, 0.5], [0.7, 0.0, 0.5], [0.7, 0.0, 0.5], [1.0, -0.4, 0.6],
                                    [1.0, -0.4, 0.6], [1.2, 0.3, 0.5]], [0, 0.5, 2.3, 2.8, 5.1, 5.9], True, 0.0), 40.0),
}


def measure(motion, seconds: float, noise: float, seed: int) -> dict:
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=noise))
    rng = np.random.default_rng(seed)
    track, ratios, radii, errors = Track(), [], [], []
    for i in range(int(seconds * RATE_HZ) + 1):
        t = i / RATE_HZ
        track = estimator.ingest(track, t, motion.sample(t).position + rng.normal(0.0, noise, 3))
        if t <= seconds / 2 or i % 15:
            continue
        prediction = estimator.predict(0, track)
        times = t + LEADS_S
        centres, r = prediction.centres_and_radii(times)
        e = np.linalg.norm(centres - np.array([motion.sample(x).position for x in times]), axis=1)
        ratios += list(e / r)
        radii += list(r)
        errors += list(e)
    ratios = np.array(ratios)
    return {"samples": len(ratios), "coverage": float(np.mean(ratios <= 1.0)),
            "max_error_over_radius": float(ratios.max()), "median_radius_m": float(np.median(radii)),
            "p99_error_m": float(np.percentile(errors, 99))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--noise", type=float, default=0.005, help="measurement noise per axis (m)")
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--output", type=Path, default=Path("results/prediction_accuracy"))
    args = parser.parse_args()
    rows = []
    print(f"{'motion':28s} {'seed':>4s} {'coverage':>9s} {'max e/r':>8s} {'median r':>9s} {'p99 err':>8s}")
    for name, (motion, seconds) in MOTIONS.items():
        for seed in range(args.seeds):
            row = {"motion": name, "seed": seed, **measure(motion, seconds, args.noise, seed)}
            rows.append(row)
            print(f"{name:28s} {seed:4d} {row['coverage']:9.4f} {row['max_error_over_radius']:8.2f} "
                  f"{row['median_radius_m'] * 1000:7.1f}mm {row['p99_error_m'] * 1000:6.1f}mm")
    args.output.mkdir(parents=True, exist_ok=True)
    (args.output / "prediction_accuracy.json").write_text(json.dumps({"noise_m": args.noise, "rows": rows}, indent=1))
    print(f"wrote {args.output / 'prediction_accuracy.json'}")


if __name__ == "__main__":
    main()
