"""``corral tree`` (trees/cli/tree.py): the dot text, a run's statuses, a bad status file."""

from __future__ import annotations

from tests.command import corral


def test_tree_prints_dot_and_statuses(tmp_path):
    proc = corral("tree")
    assert proc.returncode == 0 and "TrackBlue 1" in proc.stdout
    for leg in ("1", "2", "3", "home", "fetch"):  # every leg: routed, and watched for progress
        assert f"FollowRoute {leg}" in proc.stdout and f"Progress guard {leg}" in proc.stdout
    for step in ("Watch pick-ups", "Check pick-up 3", "Every ball held?", "SearchFromVantage"):
        assert step in proc.stdout
    assert corral("tree", "--ascii").stdout.count("Ball") >= 3
    dot = tmp_path / "tree.dot"
    assert corral("tree", "--dot", str(dot)).returncode == 0
    assert dot.read_text().lstrip().startswith("digraph")
    corral("sim", "--seed", "3", "--perception", "model", "--out", str(tmp_path))
    status = corral("tree", "--status", str(tmp_path / "tree.json")).stdout
    assert "SUCCESS" in status or "✓" in status


def test_tree_status_file_that_is_not_one_is_one_line(tmp_path):
    bad = tmp_path / "tree.json"
    bad.write_text('{"Mission": "MAYBE"}')
    proc = corral("tree", "--status", str(bad))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "Mission: expected one of SUCCESS, FAILURE, RUNNING, INVALID, got 'MAYBE'" in \
        proc.stderr and "Traceback" not in proc.stderr
