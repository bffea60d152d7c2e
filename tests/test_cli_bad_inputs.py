"""Every subcommand with a table of bad inputs: one ``error:`` line on stderr, exit code 2, no traceback,
nothing written. The checks run before any physics or search, so the whole table takes seconds.

A few cases also run as real subprocesses (the installed entry point's exit codes, undecodable bytes
in argv and on stdin). An interrupted ``run`` still writes its summary, ``run_end`` and video, and a
reused ``--out-dir`` never mixes two runs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from quadrupedgpt import cli
from quadrupedgpt.agent.trace import read_trace

DEEP = '{"h_z": ' * 60_000 + "1" + "}" * 60_000   # a JSON object nested 60,000 deep
UNWRITABLE = "/proc/quadrupedgpt-test"          # /proc takes no new files, even for root


def cases(tmp: Path) -> list[tuple[str, list[str], str]]:
    """(id, argv, a piece of the expected message)."""
    afile = tmp / "a-file"
    afile.write_text("x")
    out = str(tmp / "out")
    return [
        # the list
        ("walk-deep-params", ["walk", "--params", DEEP], "--params"),
        ("walk-negative-seed", ["walk", "--seed", "-5"], "--seed"),
        ("run-negative-seed", ["run", "sit down", "--seed", "-1", "--out-dir", out], "--seed"),
        ("walk-video-proc", ["walk", "--video", "/proc/x.mp4"], "cannot be written"),
        ("walk-video-parent-is-file", ["walk", "--video", str(afile / "x.mp4")], "cannot be written"),
        ("run-out-dir-unwritable", ["run", "sit down", "--out-dir", UNWRITABLE], "cannot be written"),
        ("chat-out-dir-unwritable", ["chat", "--out-dir", UNWRITABLE], "cannot be written"),
        ("run-non-utf8", ["run", "sit down \udcff", "--out-dir", out], "not valid UTF-8"),
        ("plan-non-utf8", ["plan", "sit \udcfe"], "not valid UTF-8"),
        ("plan-timeout-nan", ["plan", "sit", "--llm-base-url", "http://127.0.0.1:9/v1", "--llm-timeout-s", "nan"],
         "timeout_s must be a finite number"),
        ("lss-empty-scene", ["lss", "--scene", ""], "--scene is empty"),
        ("lss-blank-scene", ["lss", "--scene", "   "], "--scene is empty"),
        ("lss-json-proc", ["lss", "--terrain", "flat", "--json", "/proc/x.json"], "cannot be written"),
        ("lss-missing-image", ["lss", "--scene", "a ramp", "--image", "/nonexistent.png"], "does not exist"),
        ("walk-string-number", ["walk", "--params", '{"h_z": "0.25"}'], "must be a number"),
        ("walk-bool-number", ["walk", "--params", '{"phi": false}'], "must be a number"),
        ("walk-param-twice", ["walk", "--params", '{"h_z": 0.25, "body_height_m": 0.3}'], "given twice"),
        ("walk-too-short", ["walk", "--seconds", "0.001"], "--seconds"),
        ("bench-agent-unknown-task", ["bench", "agent", "--only", "nope", "--out-dir", out], "unknown task id"),
        ("url-credentials", ["plan", "sit", "--llm-base-url", "ftp://user:s3cret@host/v1"], "http:// or https://"),
        ("run-clipseg-no-weights", ["run", "sit down", "--segmenter", "clipseg", "--out-dir", out],
         "CLIPSeg weights"),
        # more of our own
        ("walk-unknown-terrain", ["walk", "--terrain", "moon"], "moon"),
        ("walk-vx-nan", ["walk", "--vx", "nan"], "--vx"),
        ("walk-seconds-inf", ["walk", "--seconds", "inf"], "--seconds"),
        ("walk-huge-number", ["walk", "--params", '{"h_z": 1e400}'], "h_z"),
        ("walk-not-mp4", ["walk", "--video", str(tmp / "v.avi")], ".mp4"),
        ("walk-seed-too-big", ["walk", "--seed", str(2 ** 40)], "--seed"),
        ("run-bad-url", ["run", "sit", "--llm-base-url", "not a url", "--out-dir", out], "http:// or https://"),
        ("run-rerun-not-rrd", ["run", "sit", "--rerun", str(tmp / "x.txt"), "--out-dir", out], ".rrd"),
        ("plan-budget-zero", ["plan", "sit", "--llm-model", "m", "--llm-budget-s", "0"], "budget_s"),
        ("plan-max-tokens-zero", ["plan", "sit", "--llm-model", "m", "--llm-max-tokens", "0"], "max_tokens"),
        ("plan-empty", ["plan", "   "], "empty"),
        ("lss-selection-seeds-zero", ["lss", "--terrain", "flat", "--selection-seeds", "0"], "--selection-seeds"),
        ("lss-halving-keep-zero", ["lss", "--terrain", "flat", "--halving-keep", "0"], "--halving-keep"),
        ("lss-control-steps-zero", ["lss", "--terrain", "flat", "--control-steps", "0"], "--control-steps"),
        ("lss-image-not-image", ["lss", "--scene", "a ramp", "--image", str(afile)], "not a readable image"),
        ("bench-locomotion-seeds", ["bench", "locomotion", "--seeds", "0", "--out-dir", out], "--seeds"),
        ("bench-locomotion-workers", ["bench", "locomotion", "--workers", "0", "--out-dir", out], "--workers"),
        ("bench-locomotion-deep-controller", ["bench", "locomotion", "--controller", DEEP, "--out-dir", out],
         "--controller"),
        ("bench-locomotion-json-proc", ["bench", "locomotion", "--json", "/proc/x.json", "--out-dir", out],
         "cannot be written"),
        ("bench-speed-seconds", ["bench", "speed", "--seconds", "-1", "--out-dir", out], "--seconds"),
        ("bench-speed-out-proc", ["bench", "speed", "--out-dir", UNWRITABLE], "cannot be written"),
        ("bench-planning-repeats", ["bench", "planning", "--repeats", "0", "--out-dir", out], "--repeats"),
        ("bench-instructions-limit", ["bench", "instructions", "--limit", "0", "--out-dir", out], "--limit"),
        ("bench-mapping-worlds", ["bench", "mapping", "--worlds", "0", "--out-dir", out], "--worlds"),
        ("bench-adaptation-eval-seeds", ["bench", "adaptation", "--eval-seeds", "0", "--out-dir", out],
         "--eval-seeds"),
        ("bench-lss-timing-out-proc", ["bench", "lss-timing", "--out-dir", UNWRITABLE], "cannot be written"),
        ("bench-navigation-timeout", ["bench", "navigation", "--timeout-s", "nan", "--out-dir", out],
         "--timeout-s"),
        ("bench-agent-seeds", ["bench", "agent", "--seeds", "-1", "--out-dir", out], "--seeds"),
        ("sim-bridge-seconds-nan", ["sim-bridge", "--seconds", "nan"], "--seconds"),
        ("sim-bridge-domain", ["sim-bridge", "--domain", "300"], "--domain"),
        ("sim-bridge-iface", ["sim-bridge", "--iface", "lo;rm"], "not a plain interface name"),
    ]


@pytest.fixture(autouse=True)
def _no_clipseg_weights(monkeypatch):
    monkeypatch.delenv("QUADRUPEDGPT_CLIPSEG_DIR", raising=False)


def files_under(root: Path) -> set[Path]:
    return {p for p in root.rglob("*") if p.is_file()}


def test_every_bad_input_is_one_error_line_exit_2_and_writes_nothing(tmp_path, capsys):
    checked = []
    for name, argv, piece in cases(tmp_path):
        before = files_under(tmp_path)
        rc = cli.main(argv)
        cap = capsys.readouterr()
        lines = [line for line in cap.err.splitlines() if line.strip()]
        assert rc == 2, (name, rc, cap.err[-500:])
        assert len(lines) == 1 and lines[0].startswith("error: "), (name, cap.err[-500:])
        assert piece in lines[0], (name, lines[0])
        assert "Traceback" not in cap.err and cap.out == "", name
        assert files_under(tmp_path) == before, (name, files_under(tmp_path) - before)   # nothing written
        checked.append(name)
    assert len(checked) >= 45


def test_credentials_in_a_url_are_never_echoed(tmp_path, capsys):
    rc = cli.main(["plan", "sit", "--llm-base-url", "http://user:s3cret@127.0.0.1:9/v1", "--llm-timeout-s", "2"])
    err = capsys.readouterr().err
    assert rc == 2 and "s3cret" not in err and "http://***@127.0.0.1:9/v1" in err


def test_plan_refuses_words_no_skill_matches(capsys):
    assert cli.main(["plan", "--json", "sit down && reboot"]) == 1       # no half plan: nothing runs
    out = json.loads(capsys.readouterr().out)
    assert out["skills"] == [] and out["refusal"].startswith("cannot do 'reboot'")


def _cli(*args: str, stdin: bytes | None = None, argv_bytes: list[bytes] | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    cmd = [os.fsencode(sys.executable), b"-m", b"quadrupedgpt.cli", *(os.fsencode(a) for a in args),
           *(argv_bytes or [])]
    return subprocess.run(cmd, input=stdin or b"", capture_output=True, env=env, timeout=120)


@pytest.mark.parametrize("argv, argv_bytes", [
    (["walk", "--seed", "-5"], None),
    (["lss", "--scene", ""], None),
    (["plan"], [b"sit down \xff\xfe"]),                            # undecodable bytes in argv
    (["walk", "--terrain"], None),                                 # argparse: usage + error, exit 2
])
def test_real_exit_codes_and_no_traceback(argv, argv_bytes):
    proc = _cli(*argv, argv_bytes=argv_bytes)
    err = proc.stderr.decode("utf-8", "replace")
    assert proc.returncode == 2 and "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("error: ") or ": error: " in last, err       # ours, or argparse's usage error


def test_chat_refuses_an_undecodable_line_and_goes_on(tmp_path):
    proc = _cli("chat", "--out-dir", str(tmp_path), "--no-video", stdin=b"\xff\xfe bark\nquit\n")
    err = proc.stderr.decode("utf-8", "replace")
    assert proc.returncode == 0 and "Traceback" not in err, err
    assert "not valid UTF-8" in err and b"0/0 instruction(s) done" in proc.stdout
    events = read_trace(tmp_path / "trace.jsonl")
    assert events[-1]["kind"] == "run_end" and (tmp_path / "summary.txt").is_file()


def test_interrupted_run_writes_summary_run_end_and_video_and_replaces_the_old_run(tmp_path, capsys,
                                                                                   monkeypatch):
    from quadrupedgpt.agent import Agent

    out = tmp_path / "run"
    out.mkdir()
    for stale in ("summary.txt", "semantic_map.png", "cost_map.png", "run.mp4"):
        (out / stale).write_text("an earlier run")              # what a finished earlier run left
    real, calls = Agent._run_skill, {"n": 0}

    def ctrl_c_on_the_second_skill(self, report, call, role):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(self, report, call, role)

    monkeypatch.setattr(Agent, "_run_skill", ctrl_c_on_the_second_skill)
    rc = cli.main(["run", "squat down, then sit down", "--out-dir", str(out)])
    cap = capsys.readouterr()
    assert rc == 130 and "interrupted" in cap.err and "Traceback" not in cap.err
    summary = (out / "summary.txt").read_text()
    assert "INTERRUPTED" in summary and "squat_down" in summary and "an earlier run" not in summary
    events = read_trace(out / "trace.jsonl")
    assert events[-1]["kind"] == "run_end" and events[-1]["interrupted"] is True and not events[-1]["ok"]
    assert [e["status"] for e in events if e["kind"] == "instruction_end"] == ["interrupted"]
    assert [e["name"] for e in events if e["kind"] == "skill"] == ["squat_down"]
    import imageio.v2 as imageio

    assert imageio.get_reader(out / "run.mp4").count_frames() > 10  # the video of what was done
    assert not (out / "semantic_map.png").exists() and not (out / "cost_map.png").exists()   # not stale
    assert not list(out.glob(".*partial*"))
