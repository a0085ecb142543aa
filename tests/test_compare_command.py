"""`rmini compare`'s table (pure): each summary a column, a missing figure a dash."""

from pathlib import Path

from rmini_drake.commands.compare import format_table


def test_compare_puts_each_run_in_a_column_with_its_contact_warning():
    hit = {"mode": "paper", "collided": True, "time_to_first_collision_s": 5.96, "collision_warning_s": 0.96,
           "collision_cause": "leg planned on an outdated snapshot", "replans": 0, "stops": 0, "retreats": 0}
    clear = {"mode": "predictive", "collided": False, "time_to_first_collision_s": None,
             "collision_warning_s": None, "replans": 2, "stops": 1, "retreats": 3}
    lines = format_table([(Path("a"), hit), (Path("b"), clear)]).splitlines()
    assert lines[0] == "| | a | b |"
    assert "| warning (s) | 0.96 | - |" in lines
    assert "| first contact at (s) | 5.96 | - |" in lines
    assert "| replans / stops / retreats | 0 / 0 / 0 | 2 / 1 / 3 |" in lines
