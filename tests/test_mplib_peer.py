"""The mplib peer runs as a real separate environment and process (`make peer-env`)."""

import pytest
from helpers import REPO, run_rmini

from rmini_drake.benchmarks.mplib_peer import PEER_PYTHON


@pytest.mark.skipif(not PEER_PYTHON.exists(), reason="mplib peer environment missing: run `make peer-env`")
def test_bench_compares_with_mplib_on_the_same_queries(tmp_path):
    out = tmp_path / "peer"
    result = run_rmini("bench", REPO / "scenarios" / "seed_benchmark.yaml", "--planners", "RRTConnect",
                       "--queries", "3", "--peer", "mplib", "--no-progress", "--output", out)
    assert result.returncode == 0, result.stderr
    summary = (out / "summary.md").read_text()
    assert "Peer: mplib 0.2.1 (RRTConnect)" in summary
    assert "ratio of medians (mplib / ours) against mplib's fastest setting" in summary
    rows = (out / "bench.csv").read_text().splitlines()
    # Every setting ran the same 3 queries: plan_qpos's range 0.1 and OMPL's default, each
    # with and without simplification.
    from rmini_drake.benchmarks.mplib_peer import PEER_SETTINGS
    for setting in PEER_SETTINGS:
        assert f"| {setting.label}" in summary
        assert sum(line.startswith(f"mplib:RRTConnect [{setting.label}],") for line in rows) == 3
    import json
    peer = json.loads((out / "bench.json").read_text())["peer"]
    fastest = min(peer["settings"], key=lambda r: r["median_s"])
    assert peer["fastest"] == fastest["label"] and peer["median_s"] == fastest["median_s"]
    assert {r["rrt_range"] for r in peer["settings"]} == {0.1, 0.0}
    assert {r["simplify"] for r in peer["settings"]} == {True, False}
    # Ours took turns with the peer, and the ratios use those turns.
    assert len(peer["ours_interleaved"]["rows"]) == 3 and peer["ours_interleaved"]["solved"] == 3
    assert "took turns in blocks of 10 queries" in summary


def test_missing_peer_environment_is_a_clear_error(tmp_path):
    from rmini_drake.benchmarks.mplib_peer import run_mplib_peer
    from rmini_drake.errors import RminiUserError
    with pytest.raises(RminiUserError, match="make peer-env"):
        run_mplib_peer(None, "RRTConnect", 1, 1.0, 0, python=tmp_path / "no-python")
