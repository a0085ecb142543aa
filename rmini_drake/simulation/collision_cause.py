"""Why a run's first collision happened, read from its leg log (the paper's §5.2 question).

The leg running at the moment of contact was planned on a snapshot of the obstacles.
The cause is found by re-checking that leg against its own snapshot:

- no leg was running: the arm was holding still and the obstacle ran into it, or (the
  command moving at contact) it was on a reaction of the predictive mode: braking or
  retreating;
- the obstacle was not in the snapshot (not in the scene yet): planned before it appeared;
- the arm's measured pose at contact is clear of the obstacles *where the snapshot had
  them*: the obstacle moved into the arm after planning (an outdated snapshot, the
  paper's reason);
- it is not clear there: the fault is the plan's if the commanded pose at contact touches
  the snapshot's obstacle too (planning fault), the tracking's if only the measured arm
  does (it left the planned path).
"""

from __future__ import annotations

HOLDING = "arm holding still while the obstacle ran into it"
REACTING = "arm braking or retreating (no leg running) when the obstacle ran into it"
ABSENT = "leg planned before the obstacle was in the scene"
OUTDATED = ("leg planned on an outdated snapshot: the arm was clear of the obstacle where the snapshot had it; "
            "the obstacle moved into the arm after planning")
PLANNING_FAULT = "planning fault: the planned pose at contact touches the obstacle where the snapshot had it"
TRACKING_FAULT = ("tracking fault: the planned pose at contact was clear of the snapshot, the measured arm "
                  "was not (it left the planned path)")


def _get(leg, key):
    return leg[key] if isinstance(leg, dict) else getattr(leg, key)


def running_leg(contact_time: float, legs):
    """The solved leg whose motion covers `contact_time` (None: the arm was holding)."""
    running = [leg for leg in legs if _get(leg, "solved") and _get(leg, "effective_at_s") <= contact_time
               < _get(leg, "effective_at_s") + _get(leg, "duration_s") + 1e-9]
    return running[-1] if running else None


def collision_cause(contact_time: float | None, obstacle: str | None, legs, *, moving_names: list[str],
                    measured_q=None, commanded_q=None, distances=None, commanded_moving: bool = False) -> str | None:
    """The cause of a first contact with `obstacle` at `contact_time`.

    legs: LegRecord-like objects (attributes) or dicts (from legs.json).
    moving_names: the moving obstacles, in the order of each leg's snapshot.
    measured_q, commanded_q: the arm's measured and commanded joints at contact.
    distances(q, positions) -> {obstacle name: signed distance (m)} with the moving
      obstacles at `positions` (one xyz or None per moving obstacle): the re-check.
    commanded_moving: the command was moving at contact (tells a reaction from a hold).
    """
    if contact_time is None:
        return None
    leg = running_leg(contact_time, legs)
    if leg is None:
        return REACTING if commanded_moving else HOLDING
    snapshot = [None if p is None else tuple(p) for p in _get(leg, "snapshot")]
    if obstacle in moving_names and snapshot[moving_names.index(obstacle)] is None:
        return ABSENT
    if distances(measured_q, snapshot)[obstacle] >= 0.0:
        return OUTDATED
    return PLANNING_FAULT if distances(commanded_q, snapshot)[obstacle] < 0.0 else TRACKING_FAULT
