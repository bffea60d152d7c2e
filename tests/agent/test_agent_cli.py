"""``quadrupedgpt run`` and ``quadrupedgpt chat`` through the real CLI entry point, on the simulated Go2
in the example world (instructions without navigate_to, which has its own tests)."""

from __future__ import annotations

import io

import imageio.v2 as imageio
import pytest

from quadrupedgpt import cli
from quadrupedgpt.agent.trace import read_trace


def test_run_writes_video_trace_and_summary(tmp_path, capsys):
    out = tmp_path / "run"
    rc = cli.main(["run", "squat down, then sit down", "--out-dir", str(out), "--seed", "3"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "plan: squat_down() -> stand_up() -> sit_down()" in text and "result: done" in text  # stand_up added by the planner
    events = read_trace(out / "trace.jsonl")
    assert events[0]["kind"] == "run_start" and events[0]["world"] == "bed_grass_clothes" and events[0]["seed"] == 3
    skills = [e for e in events if e["kind"] == "skill"]
    assert [s["name"] for s in skills] == ["squat_down", "stand_up", "sit_down"] and all(s["ok"] for s in skills)
    assert events[-1]["kind"] == "run_end" and events[-1]["ok"] is True
    reader = imageio.get_reader(out / "run.mp4")
    robot_s = skills[-1]["end_s"] + 1.0                      # the skills and the closing second
    assert abs(reader.count_frames() - 25 * robot_s) <= 3    # 25 frames per second of robot time
    assert reader.get_data(0).shape == (480, 960, 3)
    assert (out / "summary.txt").read_text().startswith("instruction: squat down, then sit down")


def test_run_with_a_down_endpoint_fails_before_moving(tmp_path, capsys):
    out = tmp_path / "run"
    rc = cli.main(["run", "sit down", "--out-dir", str(out), "--llm-base-url", "http://127.0.0.1:9/v1",
                   "--llm-model", "m", "--llm-timeout-s", "2"])
    err = capsys.readouterr().err
    assert rc == 2 and "robot was not moved" in err and "cannot reach http://127.0.0.1:9/v1" in err
    assert not (out / "run.mp4").exists()
    events = read_trace(out / "trace.jsonl")
    assert [e["kind"] for e in events] == ["run_start", "reasoner_call", "run_end"]
    assert events[1]["method"] == "preflight" and not events[2]["ok"] and "cannot reach" in events[2]["error"]


def test_viewer_without_display_and_rerun_without_sdk_are_clear_errors(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert cli.main(["run", "sit down", "--out-dir", str(tmp_path), "--viewer"]) == 2
    assert "--viewer needs a display" in capsys.readouterr().err
    monkeypatch.setitem(__import__("sys").modules, "rerun", None)      # as if rerun-sdk were not installed
    assert cli.main(["run", "sit down", "--out-dir", str(tmp_path), "--rerun", str(tmp_path / "r.rrd")]) == 2
    assert "pip install rerun-sdk" in capsys.readouterr().err


def test_run_writes_a_rerun_recording(tmp_path, capsys):
    pytest.importorskip("rerun")
    rrd = tmp_path / "run.rrd"
    rc = cli.main(["run", "sit down", "--out-dir", str(tmp_path), "--no-video", "--rerun", str(rrd)])
    assert rc == 0 and rrd.stat().st_size > 10_000
    assert not (tmp_path / "run.mp4").exists()


def test_chat_carries_out_each_line_in_one_simulation(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO("sit down\n\n# a comment\ngive me your paw\nstand up\nquit\n"
                                                 "squat down\n"))
    rc = cli.main(["chat", "--out-dir", str(tmp_path), "--no-video"])
    text = capsys.readouterr().out
    assert rc == 0 and "3/3 instruction(s) done" in text
    events = read_trace(tmp_path / "trace.jsonl")
    assert [e["text"] for e in events if e["kind"] == "instruction"] == ["sit down", "give me your paw", "stand up"]
    skills = [e for e in events if e["kind"] == "skill"]
    assert [s["name"] for s in skills] == ["sit_down", "lift_up_paw", "stand_up"]
    assert skills[1]["data"]["posture"] == "sitting"          # the paw was given sitting: one running sim
    assert skills[0]["end_s"] <= skills[1]["start_s"] < skills[2]["start_s"]
