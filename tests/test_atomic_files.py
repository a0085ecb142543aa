"""atomic_write and the clean-up of what a killed writer left behind."""

import os
import tempfile

from rmini_drake.atomic_files import atomic_write_text, remove_stale_temporaries


def test_what_a_killed_atomic_write_left_is_removed_and_nothing_else(tmp_path):
    atomic_write_text(tmp_path / "trial.json", "{}\n")
    # A writer killed between creating its temporary sibling and moving it into place (kill -9
    # of a sweep) leaves exactly what atomic_write creates: a hidden, uniquely named sibling.
    fd, stale = tempfile.mkstemp(prefix=".trial.json.", suffix=".json", dir=tmp_path)
    os.close(fd)
    fd, other = tempfile.mkstemp(prefix=".legs.json.gz.", suffix=".gz", dir=tmp_path)
    os.close(fd)
    (tmp_path / "notes.json").write_text("kept\n")
    remove_stale_temporaries(tmp_path, ["trial.json", "summary.json"])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["trial.json", "notes.json", os.path.basename(other)])
    remove_stale_temporaries(tmp_path, ["legs.json.gz"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.json", "trial.json"]
    assert (tmp_path / "trial.json").read_text() == "{}\n"
