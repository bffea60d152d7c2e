"""bench navigation's file names and command line: a variant run (blind, one strategy) writes its own
files and reports the command that reproduces it."""

import json
import shutil
from pathlib import Path

from quadrupedgpt.bench.navigation_report import command_line, output_stem
from quadrupedgpt.cli import main

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


def test_variants_get_their_own_stem_and_full_command():
    default = {"strategy": "both", "worlds": 30, "workers": 2, "seed0": 0, "timeout_s": 60.0,
               "blind": False, "gaits": "presets"}
    assert output_stem(default) == "navigation"
    assert command_line(default) == "quadrupedgpt bench navigation --worlds 30 --workers 2"
    blind = {**default, "strategy": "nocost", "worlds": 15, "blind": True}
    assert output_stem(blind) == "navigation_blind_nocost"
    assert command_line(blind) == "quadrupedgpt bench navigation --strategy nocost --worlds 15 --workers 2 --ground blind"
    other = {**default, "seed0": 100, "timeout_s": 30.0, "gaits": "lss"}
    assert command_line(other) == ("quadrupedgpt bench navigation --worlds 30 --seed0 100 --workers 2 "
                                   "--timeout-s 30.0 --gaits lss")


def test_report_only_rewrites_the_variant_and_leaves_the_default(tmp_path):
    shutil.copy(BENCH / "navigation_blind_nocost.json", tmp_path)
    assert main(["bench", "navigation", "--report-only", "--blind", "--strategy", "nocost",
                 "--out-dir", str(tmp_path)]) == 0
    assert not (tmp_path / "navigation.md").exists()
    md = (tmp_path / "navigation_blind_nocost.md").read_text()
    episodes = json.loads((tmp_path / "navigation_blind_nocost.json").read_text())["episodes"]
    assert md.startswith("# Navigation benchmark: navigate_to in closed loop, blind controller")
    assert f"--strategy nocost --worlds {len(episodes)} --workers" in md and "--ground blind --state truth`" in md
    assert "## Pictures" not in md
