from rmini_drake.simulation import collision_cause as cc


def _leg(effective, duration, snapshot):
    return {"solved": True, "effective_at_s": effective, "duration_s": duration, "snapshot": snapshot}


def test_causes_are_read_from_the_leg_running_at_contact():
    legs = [_leg(0.1, 2.0, [None]), _leg(2.2, 2.0, [(1.5, 0.0, 0.5)])]
    assert cc.collision_cause(None, None, None, legs) is None
    assert cc.collision_cause(1.0, 0, (0.4, 0, 0.5), legs) == cc.ABSENT
    assert cc.collision_cause(3.0, 0, (0.4, 0, 0.5), legs) == cc.APPROACHED
    assert cc.collision_cause(3.0, 0, (1.5, 0, 0.5), legs) == cc.WAS_THERE
    assert cc.collision_cause(5.0, 0, (0.4, 0, 0.5), legs) == cc.HOLDING  # after the last leg ended
