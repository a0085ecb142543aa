"""NewestFirstMemo: computes once per key, keeps only the newest entries."""

import pytest

from rmini_drake.bounded_cache import NewestFirstMemo


def test_a_key_is_computed_once_and_the_oldest_is_forgotten_first():
    calls = []

    def compute(key):
        return lambda: calls.append(key) or key * 10

    dut = NewestFirstMemo(2)
    assert dut.get(1, compute(1)) == 10
    assert dut.get(1, compute(1)) == 10
    assert calls == [1]
    dut.get(2, compute(2))
    dut.get(1, compute(1))  # a hit does not make 1 the newest
    dut.get(3, compute(3))
    assert len(dut) == 2
    assert 1 not in dut and 2 in dut and 3 in dut
    assert dut.get(1, compute(1)) == 10
    assert calls == [1, 2, 3, 1]


def test_a_computation_that_raises_is_not_remembered():
    dut = NewestFirstMemo(4)

    def fail():
        raise RuntimeError("no timing")

    with pytest.raises(RuntimeError, match="no timing"):
        dut.get("k", fail)
    assert "k" not in dut
    assert dut.get("k", lambda: None) is None  # None is a value like any other
    assert dut.get("k", fail) is None


def test_a_memo_with_no_room_is_refused():
    with pytest.raises(ValueError, match="at least one entry, not 0"):
        NewestFirstMemo(0)
