"""A walk that stops mid-stride, then a posture: the settle stand_up after navigate_to (held-out task
h15, generated room 6). The walk ends with one diagonal pair standing in the tall high_step stance;
a 1.5 s stand from there tipped the Go2 over (roll 1.0 rad) before its lifted feet were down. Ground
truth: the simulator's body, measured by the skills."""

from __future__ import annotations

from quadrupedgpt import cli
from quadrupedgpt.agent.trace import read_trace


def test_the_stand_after_a_walk_that_stopped_mid_stride_keeps_the_robot_up(tmp_path, capsys):
    out = tmp_path / "run"
    rc = cli.main(["run", "go to the second white box, then give me your paw", "--world", "generated",
                   "--seed", "6", "--no-video", "--out-dir", str(out)])
    text = capsys.readouterr().out
    assert rc == 0 and "result: done" in text, text
    skills = [e for e in read_trace(out / "trace.jsonl") if e["kind"] == "skill"]
    assert [s["name"] for s in skills] == ["navigate_to", "stand_up", "lift_up_paw"], text
    settle = skills[1]
    assert settle["role"] == "settle" and settle["ok"] and settle["data"]["posture"] == "standing"
    assert settle["data"]["fell"] is None
