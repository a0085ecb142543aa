"""Space-time checks: does a timed joint trajectory keep clear of the predicted occupancy?

A trajectory is sampled in time so that, between two samples, no point of the arm moves
more than `MAX_SAMPLE_MOTION_M` (the model's displacement bound) and no more than
`MAX_SAMPLE_DT_S` passes (or a multiple of both, `coarseness`: coarser where motions are only
ranked). At each sample the arm is placed at q(t) and every obstacle's shape at its
predicted centre for t; Drake's signed-distance query gives the clearance d, and the
sample passes when d >= r(t) + margin + allowance, with r the prediction's radius (the
largest of the sample and its neighbours) and the allowance half of the arm's and the
centre's motion to the neighbouring samples: what lies between samples is covered too.

Distances are cached per sample: when only the obstacle moves (a leg tried with another
start delay), d(q, c') >= d(q, c) - |c' - c| certifies many samples without a query.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from rmini_drake.planning.world import PlanningWorld
from rmini_drake.predictive.prediction import ScenePrediction
from rmini_drake.systems.collision_monitor import ObstacleDistances

MAX_SAMPLE_MOTION_M = 0.03
MAX_SAMPLE_DT_S = 0.05
DISTANCE_CUTOFF_M = 1.5
# A sample that fails only by the between-samples allowance (a fast obstacle moves far in
# one step) is checked again with samples this many times finer on both sides, up to twice.
REFINE_FACTOR = 4
MAX_REFINEMENTS = 2
# No motion the mode checks is longer (a leg, a wait, a period of parking): a longer span is a
# bug upstream, and sampling it at >= 1 ms steps would fill memory rather than fail.
MAX_SAMPLED_SPAN_S = 3600.0
# Distances kept for a pose many samples share (a parked arm, the hold after a command): the
# re-check's hold window slides 20 ms a tick, so earlier ticks' entries bound most of this
# tick's samples. Measured (recheck_ab, the 60 s demo run, 2,647 re-checks): keeping only the
# last, p95 10 queries and 10,885 in all; 128, p95 4 and 6,554, the same answers.
POSE_CACHE_ENTRIES = 128


def _check_span(what: str, t0: float, t1: float) -> None:
    # (math, not numpy: this runs for every sampled motion; numpy on two scalars took 1.4 us, math 0.07 us.)
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 - t0 > MAX_SAMPLED_SPAN_S:
        raise ValueError(f"SpaceTimeChecker.{what}: the span [{t0}, {t1}] s is not finite or longer than "
                         f"{MAX_SAMPLED_SPAN_S:g} s; no motion the mode checks is (a caller computed a bad end time)")


@dataclass
class SampledMotion:
    """A trajectory sampled for checking: times (absolute), joints, and arm motion to the next sample."""

    times: np.ndarray
    qs: np.ndarray
    arm_step_m: np.ndarray  # bound on any arm point's motion from sample k to k + 1 (len n - 1)
    evaluate: object = None  # q(t) at any time (for refining near misses), or None
    shift: float = 0.0  # evaluate(t - shift) gives q(t)
    at_rest: bool = False  # every sample holds the same joints

    def shifted(self, dt: float) -> SampledMotion:
        return SampledMotion(self.times + dt, self.qs, self.arm_step_m, self.evaluate, self.shift + dt, self.at_rest)

    def q_at(self, t: float) -> np.ndarray:
        return np.asarray(self.evaluate(t - self.shift), dtype=float)


@dataclass(frozen=True)
class Conflict:
    time_s: float
    obstacle: int
    slack_m: float  # clearance minus what the prediction needs there (negative)


def _margin_around(margin_m, k: int) -> float:
    """The margin a refinement of sample k keeps: the largest of it and its neighbours'."""
    if np.ndim(margin_m) == 0:
        return float(margin_m)
    return float(np.max(margin_m[max(k - 1, 0):k + 2]))


class SpaceTimeChecker:
    """Checks timed arm motions against a ScenePrediction with Drake distance queries."""

    def __init__(self, world: PlanningWorld):
        self._distances = ObstacleDistances(world, DISTANCE_CUTOFF_M)
        self._bounds = np.asarray(world.displacement_bounds, dtype=float)
        self.queries = 0

    def sample(self, trajectory, t0: float, t1: float, *, coarseness: float = 1.0) -> SampledMotion:
        """Samples `trajectory` (value(t), velocity(t)) over [t0, t1] at the checking resolution
        (coarseness times coarser: still sound, each sample keeping half its neighbours' motion)."""
        _check_span("sample", t0, t1)
        max_dt, max_motion = coarseness * MAX_SAMPLE_DT_S, coarseness * MAX_SAMPLE_MOTION_M
        times, t = [t0], t0
        while t < t1 - 1e-9:
            speed = float(self._bounds @ np.abs(trajectory.velocity(t)))
            dt = max_dt if speed < 1e-9 else min(max_dt, max_motion / speed)
            t = min(t1, t + max(dt, 1e-3))
            times.append(t)
        return self._sampled(np.array(times), trajectory.value)

    def _sampled(self, times: np.ndarray, evaluate, shift: float = 0.0) -> SampledMotion:
        qs = np.array([evaluate(s - shift) for s in times])
        steps = self.arm_steps(qs)
        return SampledMotion(times, qs, steps, evaluate, shift, at_rest=not np.any(steps))

    def distances(self, q, centres) -> np.ndarray:
        """Arm-obstacle clearances with each obstacle at the given centre (None: absent)."""
        self.queries += 1
        return self._distances.distances(np.asarray(q, dtype=float), centres)

    def arm_steps(self, qs: np.ndarray) -> np.ndarray:
        """Bound on any arm point's motion between consecutive joint samples (m)."""
        return np.atleast_1d(self._bounds @ np.abs(np.diff(qs, axis=0)).T) if len(qs) > 1 else np.zeros(0)

    def displacement_from(self, q, qs: np.ndarray) -> np.ndarray:
        """Bound on any arm point's distance between pose q and each of qs (m)."""
        return np.abs(np.atleast_2d(qs) - np.asarray(q, dtype=float)) @ self._bounds

    def hold(self, q, t0: float, t1: float, *, coarseness: float = 1.0) -> SampledMotion:
        """q held from t0 to t1, sampled at the checking resolution (or coarseness times coarser)."""
        _check_span("hold", t0, t1)
        times = np.linspace(t0, t1, max(2, int(np.ceil((t1 - t0) / (coarseness * MAX_SAMPLE_DT_S))) + 1))
        q = np.asarray(q, dtype=float)
        return SampledMotion(times, np.tile(q, (len(times), 1)), np.zeros(len(times) - 1), lambda _t: q, at_rest=True)

    def requirements(self, motion: SampledMotion, prediction: ScenePrediction, margin_m,
                     allowance: bool = True):
        """Predicted centres per sample (n_samples, n_obstacles, 3; NaN: not seen yet) and the
        clearance each sample must show (n_samples, n_obstacles). margin_m: one margin, or one per sample."""
        centres, needed, bare = self._requirements(motion, prediction, margin_m)
        return centres, (needed if allowance else bare)

    def _requirements(self, motion: SampledMotion, prediction: ScenePrediction, margin_m):
        """Centres, the clearance each sample must show with the between-samples allowance, and without it."""
        centres, radii = prediction.at_arrays(motion.times)
        n, m = radii.shape
        if m == 0:
            return centres, radii, radii
        margin_m = np.asarray(margin_m, dtype=float)
        if margin_m.ndim == 1:
            margin_m = margin_m[:, None]
        bare = radii + margin_m
        # (Written out with slices: np.vstack / np.nan_to_num / np.linalg.norm cost more than
        # the arithmetic on these short arrays, and this runs for every check.)
        step = np.zeros((n, m))
        previous = np.zeros((n, m))  # the step into each sample (none into the first)
        if n > 1:
            travel = centres[1:] - centres[:-1]  # NaN for an obstacle not seen (no travel)
            travel = np.sqrt(np.add.reduce(travel * travel, axis=2))
            travel[np.isnan(travel)] = 0.0
            step[:-1] = motion.arm_step_m[:, None] + travel
            previous[1:] = step[:-1]
        allowance = 0.5 * np.maximum(step, previous)
        neighbour = radii.copy()  # the largest radius of each sample and its neighbours
        if n > 1:
            np.maximum(neighbour[:-1], radii[1:], out=neighbour[:-1])
            np.maximum(neighbour[1:], radii[:-1], out=neighbour[1:])
        return centres, neighbour + margin_m + allowance, bare

    @staticmethod
    def _placed(row: np.ndarray) -> list:
        """One sample's centres as the distance query takes them (None: not seen yet)."""
        return [None if np.isnan(c[0]) else c for c in row]

    def _query(self, q, row: np.ndarray) -> np.ndarray:
        self.queries += 1
        return self._distances.distances(q, self._placed(row))

    @staticmethod
    def _cache_certified(cache: dict, keys: list, centres: np.ndarray, needed: np.ndarray, seen: np.ndarray):
        """Per sample: a cached distance (same joints, other obstacle centres) proves it clear.
        A key shared by many samples (one pose held) keeps a stack of distances: each obstacle's
        bound is the best over the stack, d(q, c') >= max_e (d_e - |c' - c_e|)."""
        single, stacked = [], {}
        for i, key in enumerate(keys):
            entry = cache.get(key)
            if entry is None:
                continue
            if entry[0].ndim == 2:
                single.append(i)
            else:
                stacked.setdefault(key, []).append(i)
        certified = np.zeros(len(keys), dtype=bool)
        if single:
            ref_c = np.array([cache[keys[i]][0] for i in single])
            ref_d = np.array([cache[keys[i]][1] for i in single])
            bound = ref_d - np.linalg.norm(centres[single] - ref_c, axis=2)  # NaN (fails) where either is unseen
            certified[single] = np.all(~seen[single] | (bound >= needed[single]), axis=1)
        for key, rows in stacked.items():
            ref_c, ref_d = cache[key]  # (entries, obstacles, 3), (entries, obstacles)
            moved = centres[rows][:, None] - ref_c[None]
            bounds = ref_d[None] - np.sqrt(np.add.reduce(moved * moved, axis=3))
            bound = np.max(np.where(np.isnan(bounds), -np.inf, bounds), axis=1)  # unseen: no proof
            certified[rows] = np.all(~seen[rows] | (bound >= needed[rows]), axis=1)
        return certified

    @staticmethod
    def _remember(cache: dict, key, centres_row: np.ndarray, d: np.ndarray, shared: bool) -> None:
        """Keeps a measured distance: the latest for a sample's own key, a bounded stack for a key
        many samples share (a held pose, whose samples next tick lie between this tick's)."""
        if not shared:
            cache[key] = (centres_row, d)
            return
        entry = cache.get(key)
        if entry is None or entry[0].ndim == 2:
            cache[key] = (centres_row[None].copy(), d[None].copy())
            return
        keep = max(0, len(entry[0]) - (POSE_CACHE_ENTRIES - 1))  # the newest, POSE_CACHE_ENTRIES in all
        cache[key] = (np.concatenate([entry[0][keep:], centres_row[None]]),
                      np.concatenate([entry[1][keep:], d[None]]))

    def first_conflict(self, motion: SampledMotion, prediction: ScenePrediction, margin_m,
                       cache: dict | None = None, order: list[int] | None = None, depth: int = 0,
                       keys=None, requirements=None, refine_until: float = np.inf) -> Conflict | None:
        """The earliest-checked failing sample, or None when the whole motion keeps clear.

        margin_m: one margin, or one per sample (a sample's finer refinement keeps its own).

        cache: {key: (centres, distances)} from an earlier check of the same joint samples
        (other obstacle times or a newer prediction); keys: one per sample (default: the sample
        index), naming the joint sample it holds; order: sample indices to try first (where a similar
        motion failed), so a failing motion is usually rejected after one query.
        requirements: `_requirements(motion, prediction, margin_m)` already worked out (for
        another motion with the same times and arm steps: see parked_clear_until).
        refine_until: a sample later than this that fails only by the between-samples allowance
        is not refined but answered as a conflict there (still sound: a near miss is not proved
        clear). The re-check only watches a conflict beyond its reaction horizon, so resolving a
        near miss there changes no decision; half its slowest ticks did that.
        """
        centres, needed, bare = requirements or self._requirements(motion, prediction, margin_m)
        n = len(motion.times)
        if needed.shape[1] == 0:
            return None
        if motion.at_rest and n:
            # One pose throughout: each measured distance bounds every other sample's through
            # how far the obstacle moved (d(q, c') >= d(q, c) - |c' - c|), so all samples share
            # one cache entry and an arm far from the obstacle needs a query or two, not one per sample.
            keys = [("at_rest", motion.qs[0].tobytes())] * n
            cache = {} if cache is None else cache
        keys = list(range(n)) if keys is None else keys
        shared_keys = {key for key, count in Counter(keys).items() if count > 1} if cache is not None else set()
        seen = ~np.isnan(centres[:, :, 0])
        # Samples with nothing to check, or proved clear by a cached distance, are skipped at once.
        skip = ~np.any(seen & np.isfinite(needed), axis=1)
        if cache:
            skip |= self._cache_certified(cache, keys, centres, needed, seen)
        indices = np.arange(n)
        if order:
            first = [k for k in order if 0 <= k < n]
            tried = set(first)
            indices = np.array(first + [k for k in range(n) if k not in tried], dtype=int)
        # Visited in that order; each sample not skipped is proved clear by the last sample
        # measured here (the reference, see _proved_by) or measured itself. The proof is worked
        # out for all the samples still to visit at once after each measurement.
        todo = np.flatnonzero(~skip[indices])
        reference = None
        while len(todo):
            if reference is not None:
                todo = todo[~self._proved_by(reference, motion.qs[indices[todo]], centres[indices[todo]],
                                             needed[indices[todo]], seen[indices[todo]])]
                if not len(todo):
                    break
            k = int(indices[todo[0]])
            todo = todo[1:]
            key = keys[k]
            # (An entry this check wrote for a shared key is the reference itself.)
            d = self._query(motion.qs[k], centres[k])
            reference = (motion.qs[k], centres[k], d)
            if cache is not None:
                self._remember(cache, key, centres[k], d, key in shared_keys)
            slack = np.where(seen[k], d - needed[k], np.inf)
            j = int(np.argmin(slack))
            if slack[j] < 0:
                if np.all(np.where(seen[k], d - bare[k], np.inf) >= 0) and motion.evaluate is not None \
                        and depth < MAX_REFINEMENTS and motion.times[k] <= refine_until \
                        and self._refined_clear(motion, k, prediction, _margin_around(margin_m, k), depth,
                                                cache, key):
                    continue  # only the between-samples allowance failed, and finer samples pass
                return Conflict(float(motion.times[k]), j, float(slack[j]))
        return None

    def _proved_by(self, reference, qs, rows, needed, seen) -> np.ndarray:
        """Per sample (joints qs, centres rows): whether a sample already measured (reference:
        joints, centres, distances) proves it keeps `needed`: d(q', c') >= d(q, c) - (how far
        any arm point moves from q to q') - |c' - c|. Far from the obstacles most samples of a
        motion need no query of their own."""
        q_ref, c_ref, d_ref = reference
        arm = np.abs(qs - q_ref) @ self._bounds
        moved = rows - c_ref
        bound = d_ref - arm[:, None] - np.sqrt(np.add.reduce(moved * moved, axis=2))  # NaN where either is unseen
        return np.all(~seen | (bound >= needed), axis=1)

    def parked_clear_until(self, poses, t0: float, t1: float, prediction: ScenePrediction, margin_m: float, *,
                           coarseness: float = 1.0, refine: bool = True) -> list[float]:
        """For each pose held from t0 to t1: when it first comes within margin_m of the predicted
        occupancy (inf: never). The holds share their sample times, so the predicted centres
        and what each sample must keep are worked out once for all of them.
        refine=False: a sample failing only by the obstacles' travel to its neighbours is not
        refined (the answer may come a sample sooner), for ranking poses cheaply: refinement was
        most of the time of scoring two dozen refuges."""
        holds = [self.hold(q, t0, t1, coarseness=coarseness) for q in poses]
        if not refine:
            holds = [SampledMotion(h.times, h.qs, h.arm_step_m, None, at_rest=True) for h in holds]
        if not holds:
            return []
        shared = self._requirements(holds[0], prediction, margin_m)
        conflicts = [self.first_conflict(hold, prediction, margin_m, requirements=shared) for hold in holds]
        return [np.inf if c is None else c.time_s for c in conflicts]

    def _refined_clear(self, motion: SampledMotion, k: int, prediction, margin_m: float, depth: int,
                       cache: dict | None = None, key=None) -> bool:
        """Samples REFINE_FACTOR times finer on both sides of sample k keep clear (their own allowances).
        With a cache, the finer samples' distances are kept too, named by sample k's key and
        their times along the motion (so a re-check next tick, or the same leg tried with
        another start delay, reuses them)."""
        lo, hi = motion.times[max(k - 1, 0)], motion.times[min(k + 1, len(motion.times) - 1)]
        count = REFINE_FACTOR * (2 if 0 < k < len(motion.times) - 1 else 1) + 1
        finer = self._sampled(np.linspace(lo, hi, count), motion.evaluate, motion.shift)
        keys = None
        if cache is not None:
            span = (round(float(lo - motion.shift), 6), round(float(hi - motion.shift), 6))
            keys = [(key, "finer", span, i) for i in range(count)]
        return self.first_conflict(finer, prediction, margin_m, cache=cache, depth=depth + 1, keys=keys) is None

    def intrusion(self, motion: SampledMotion, prediction: ScenePrediction, margin_m: float,
                  cache: dict | None = None, until_s: float = np.inf) -> float:
        """How far and how long the motion goes into the predicted occupancy (m s, summed over
        obstacles and samples up to until_s): 0 for a motion that keeps clear; ranks motions
        that do not. cache: each sample's distances in first_conflict's form (key: sample
        index), reused where present and filled where not."""
        centres, needed = self.requirements(motion, prediction, margin_m, allowance=False)
        if needed.shape[1] == 0 or len(motion.times) < 2:
            return 0.0
        needed = np.minimum(needed, 10.0)
        seen = ~np.isnan(centres[:, :, 0])
        dt = np.diff(motion.times, append=motion.times[-1])
        total = 0.0
        for k, d in self._measured(motion, centres, needed, seen, until_s, cache, wanted=dt > 0):
            total += float(np.sum(np.maximum(0.0, np.where(seen[k], needed[k] - d, 0.0)))) * dt[k]
        return total

    def _measured(self, motion: SampledMotion, centres, needed, seen, until_s: float, cache: dict | None,
                  wanted=None):
        """(k, distances) for each sample up to until_s with an obstacle seen (and wanted[k])
        that no sample measured before it proves to keep `needed` (samples so proved have
        nothing to add); cached distances (key: sample index) are reused, new ones cached."""
        times = motion.times
        wanted = np.ones(len(times), dtype=bool) if wanted is None else np.asarray(wanted, dtype=bool)
        todo = np.flatnonzero(seen.any(axis=1) & wanted & (times <= until_s))
        cached = np.array([cache is not None and int(k) in cache for k in todo], dtype=bool)
        reference = None
        while len(todo):
            if reference is not None:
                # Proved by the last sample measured: nothing to add (cached samples still count).
                keep = cached | ~self._proved_by(reference, motion.qs[todo], centres[todo], needed[todo], seen[todo])
                todo, cached = todo[keep], cached[keep]
                if not len(todo):
                    break
            k, from_cache = int(todo[0]), bool(cached[0])
            todo, cached = todo[1:], cached[1:]
            if from_cache:
                d = cache[k][1]
            else:
                d = self._query(motion.qs[k], centres[k])
                if cache is not None:
                    cache[k] = (centres[k], d)
            reference = (motion.qs[k], centres[k], d)
            yield k, d

    def nominal_contact(self, motion: SampledMotion, prediction: ScenePrediction, until_s: float = np.inf,
                        cache: dict | None = None) -> bool:
        """Whether the motion touches an obstacle that follows its best-guess centres (see
        nominal_guess) at a sample up to until_s."""
        return self.nominal_guess(motion, prediction, until_s, cache=cache)[0] < np.inf

    def nominal_guess(self, motion: SampledMotion, prediction: ScenePrediction, until_s: float = np.inf, *,
                      ceiling_m: float = 0.0, cache: dict | None = None) -> tuple[float, float]:
        """The best guess of what the motion meets, for ranking options none of which is
        predicted safe: the obstacles follow their best-guess centres (ScenePrediction's nominal
        centres: the periodic replay, the analog, the recent motion's trend, or the filter's
        line; no uncertainty radius, no margin). Returns (the time of the first sample up to
        until_s touching one, inf: none; the least distance up to then where below ceiling_m,
        else ceiling_m). One walk: samples
        proved to keep ceiling_m are not measured, and it ends at the first contact.
        cache: as `intrusion`'s; only its samples measured at the same centres are reused, and it
        is not written to (its entries stay those of the occupancy's centres)."""
        centres = prediction.nominal_at_arrays(motion.times)
        if centres.shape[1] == 0:
            return np.inf, ceiling_m
        same = {k: v for k, v in (cache or {}).items() if isinstance(k, (int, np.integer))
                and k < len(motion.times) and np.array_equal(v[0], centres[k], equal_nan=True)}
        seen = ~np.isnan(centres[:, :, 0])
        kept = np.full(centres.shape[:2], ceiling_m)  # what each sample must keep to add nothing
        least = ceiling_m
        for k, d in self._measured(motion, centres, kept, seen, until_s, same):
            nearest = float(np.min(np.where(seen[k], d, np.inf)))
            least = min(least, nearest)
            if nearest < 0.0:
                return float(motion.times[k]), least
        return np.inf, least

    def min_slack(self, motion: SampledMotion, prediction: ScenePrediction) -> float:
        """The smallest clearance minus requirement over the motion (no early exit)."""
        centres, needed = self.requirements(motion, prediction, 0.0)
        if needed.shape[1] == 0:
            return np.inf
        seen = ~np.isnan(centres[:, :, 0])
        worst = np.inf
        for k in range(len(motion.times)):
            if not seen[k].any():
                continue
            d = self._query(motion.qs[k], centres[k])
            worst = min(worst, float(np.min(np.where(seen[k], d - needed[k], np.inf))))
        return worst
