"""`missionctl sim`: the summary, the log, the plots, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from missionctl.cli import main


def test_sim_json_summary_has_the_documented_fields_and_the_files_are_written(tmp_path):
    log, plot, path = tmp_path / "run.jsonl", tmp_path / "fig7.png", tmp_path / "fig3.png"
    result = CliRunner().invoke(main, ["sim", "--scenario", "helpers", "--json", "--log", str(log),
                                       "--plot", str(plot), "--trajectory", str(path)])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert set(summary) >= {"scenario", "seed", "outcome", "sim_time", "ticks", "transitions", "exceptions",
                            "said", "motivations_final", "pose_error"}
    assert summary["scenario"] == "helpers" and summary["outcome"] == "delivered"
    assert set(summary["transitions"][0]) == {"t", "from", "to", "cause"}
    assert set(summary["motivations_final"]) == {"curiosity", "frustration", "homesickness", "anger"}
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    samples = [x for x in lines if x["type"] == "sample"]
    assert len(samples) >= summary["sim_time"]  # at least once a simulated second
    assert lines[-1]["type"] == "end" and lines[-1]["outcome"] == "delivered"
    for png in (plot, path):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


def test_a_seed_on_the_command_line_overrides_the_scenarios():
    # (that a seed gives the same run again, byte for byte: test_provenance, test_fax_mission)
    a = json.loads(CliRunner().invoke(main, ["sim", "--scenario", "helpers", "--json", "--seed", "5"]).stdout)
    assert a["seed"] == 5


def test_an_unknown_scenario_is_a_clear_error_with_a_suggestion():
    result = CliRunner().invoke(main, ["sim", "--scenario", "no_helper"])
    assert result.exit_code == 1
    assert "no_helpers" in result.output and "Traceback" not in result.output


def test_sim_says_the_missions_warnings_before_it_runs(tmp_path):
    exec_data = Path(__file__).parent / "data" / "exec"
    text = (exec_data / "go_east.cdl").read_text()
    (tmp_path / "m.cdl").write_text(text.replace("    Idle -> Go", "    state Spare: Stop();\n    Idle -> Go"))
    scenario = (exec_data / "scenario.yaml").read_text().replace("map: two_rooms.yaml",
                                                                 f"map: {exec_data / 'two_rooms.yaml'}")
    (tmp_path / "s.yaml").write_text(scenario.replace("mission: go_east.cdl", "mission: m.cdl"))
    result = CliRunner().invoke(main, ["sim", "--scenario", str(tmp_path / "s.yaml"), "--json"])
    assert result.exit_code == 0, result.output
    assert f"{tmp_path / 'm.cdl'}:12:11: warning: state 'Spare' is unreachable" in result.stderr
    assert json.loads(result.stdout)["outcome"] == "arrived"
