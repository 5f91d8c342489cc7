"""Why did it do that: write events, `why`, `sim --without`, `diff` and `plot` from logs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from missionctl.cli import main
from missionctl.fixedpoint import fixed

RUNNER = CliRunner()


def sim(tmp: Path, name: str, *args: str) -> tuple[Path, list[dict]]:
    log = tmp / f"{name}.jsonl"
    result = RUNNER.invoke(main, ["sim", "--scenario", "no_helpers", "--quiet", "--log", str(log), *args])
    assert result.exit_code == 0, result.output
    return log, [json.loads(line) for line in log.read_text().splitlines()]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple[Path, list[dict]]]:
    tmp = tmp_path_factory.mktemp("runs")
    return {"plain": sim(tmp, "plain", "--plot", str(tmp / "sim7.png"), "--trajectory", str(tmp / "sim3.png")),
            "without": sim(tmp, "without", "--without", "Pining"), "tmp": (tmp, [])}


def gave_up(log: list[dict]) -> float:
    return next(r["t"] for r in log if r["type"] == "transition" and r["to"] == "GiveUp")


def test_every_write_is_an_event_with_its_writer_and_statement(runs):
    _, log = runs["plain"]
    writes = [r for r in log if r["type"] == "write"]
    assert {w["by"].split()[0] for w in writes} >= {"process", "transition", "every", "enter"}
    reset = next(w for w in writes if w["by"] == "transition Idle -> GoToFaxRoom")
    assert (reset["name"], reset["op"], reset["before"], reset["after"]) == ("homesickness", "=", 0.5, 0.0)
    from missionctl.resources import data_dir

    line = next(i for i, s in enumerate((data_dir("missions") / "fax_delivery.cdl").read_text().splitlines(), 1)
                if "Idle -> GoToFaxRoom" in s)
    assert reset["source"].startswith(f"fax_delivery.cdl:{line}:")
    # the writes replay the motivations exactly: every sample is the sum of the writes before it
    values = {k: fixed(v) for k, v in log[0]["motivations"].items()}
    for r in log:
        if r["type"] == "write":
            assert fixed(r["before"]) == values[r["name"]]
            values[r["name"]] = fixed(r["after"])
        elif r["type"] == "sample":
            assert {k: fixed(v) for k, v in r["motivations"].items()} == values


def test_the_no_helpers_give_up_comes_at_170_s_with_exact_arithmetic(runs):
    """19 x 0.04 from 0 is 0.76, which `homesickness > 0.76` does not pass; floats gave up a step early, at 160 s."""
    _, log = runs["plain"]
    assert gave_up(log) == 170.0


def test_why_explains_homesickness_at_the_give_up_from_its_writes(runs):
    path, log = runs["plain"]
    result = RUNNER.invoke(main, ["why", str(path), "--at", str(gave_up(log)), "--json"])
    assert result.exit_code == 0, result.output
    e = json.loads(result.stdout)
    assert set(e) >= {"t", "event", "condition", "values", "writes"}
    assert e["event"] == "transition WaitInCorridor -> GiveUp" and e["condition"] == "homesickness > 0.76"
    writes = [w for w in e["writes"] if w["name"] == "homesickness"]
    for w in writes:
        assert set(w) >= {"name", "by", "source", "count", "delta", "first", "last"}
    by = {w["by"]: w for w in writes}
    assert by["transition Idle -> GoToFaxRoom"]["delta"] == 0.0  # set to 0 on accepting the request
    assert by["process Pining"]["count"] == 4 and by["process Pining"]["first"] == 140.0
    assert by["process Homesickness"]["count"] == 17
    assert sum(fixed(w["delta"]) for w in writes) == fixed(e["values"]["homesickness"])  # the sum is the value
    text = RUNNER.invoke(main, ["why", str(path), "--at", "171"]).stdout  # the last decision before 171 s
    assert "WaitInCorridor -> GiveUp" in text and "4 x +0.04 = +0.16" in text and "process Pining" in text


def test_why_before_anything_happened_is_a_clear_error(runs):
    path, _ = runs["plain"]
    result = RUNNER.invoke(main, ["why", str(path), "--at", "1"])
    assert result.exit_code == 1 and "no transition or exception at or before 1 s" in result.output
    assert "Traceback" not in result.output


def test_without_pining_the_robot_gives_up_later_and_diff_says_from_when(runs):
    plain, log = runs["plain"]
    without, other = runs["without"]
    assert gave_up(other) > gave_up(log)
    assert not any(r["type"] == "write" and r["by"] == "process Pining" for r in other)
    result = RUNNER.invoke(main, ["diff", str(plain), str(without), "--json"])
    assert result.exit_code == 0, result.output
    d = json.loads(result.stdout)
    assert d["differ_from"] == 140.0  # Pining's first firing in the corridor
    assert d["a"]["type"] == "write" and d["a"]["by"] == "process Pining"
    changed = [p for p in d["transitions"] if not p["same"]]
    assert changed[0]["a"]["to"] == "GiveUp" and changed[0]["b"]["to"] == "GiveUp"
    text = RUNNER.invoke(main, ["diff", str(plain), str(without)]).stdout
    assert "the runs differ from 140 s" in text and "without Pining" in text


def test_a_run_diffed_against_itself_does_not_differ(runs):
    plain, _ = runs["plain"]
    d = json.loads(RUNNER.invoke(main, ["diff", str(plain), str(plain), "--json"]).stdout)
    assert d["differ_from"] is None and all(p["same"] for p in d["transitions"])


@pytest.mark.parametrize("name, hint", [("Pinning", "did you mean 'Pining'?"),
                                        ("Frustrate", "did you mean 'Frustrated'?"),
                                        ("DetectSound", "did you mean 'DetectSoundMotivated'?")])
def test_an_unknown_name_for_without_is_a_clear_error_with_did_you_mean(name, hint):
    result = RUNNER.invoke(main, ["sim", "--scenario", "no_helpers", "--quiet", "--without", name])
    assert result.exit_code == 1
    assert f"--without {name}" in result.output and hint in result.output and "Traceback" not in result.output


def test_without_a_trigger_keeps_its_condition_and_drops_its_effects():
    from missionctl.compiler import compile_file
    from missionctl.compiler.without import without
    from missionctl.resources import data_dir

    fsa = compile_file(data_dir("missions") / "fax_delivery.cdl")
    lean = without(fsa, ["DetectSoundMotivated", "Frustrated", "Pining",
                         "on sound_level > 3 and anger > 0.75"])
    attend = [t for t in lean.transitions if t.target == "AttendSound"]
    assert attend and all(t.cause == "DetectSoundMotivated" and not t.effects for t in attend)
    assert [x.name for x in lean.exceptions] == ["NoProgress"]
    assert [p.name for p in lean.processes] == ["Curiosity", "Frustration", "Homesickness", "Anger"]
    assert [r.label for r in lean.reactions] == ["on sound_level > 3 and curiosity <= 0.4"]


def test_plot_redraws_the_demos_figures_from_its_log(runs):
    """`sim --plot --trajectory` and `plot LOG --fig7 --trajectory` draw the same pixels, both from log records."""
    path, _ = runs["plain"]
    tmp, _ = runs["tmp"]
    result = RUNNER.invoke(main, ["plot", str(path), "--fig7", str(tmp / "log7.png"),
                                  "--trajectory", str(tmp / "log3.png")])
    assert result.exit_code == 0, result.output
    assert (tmp / "log7.png").read_bytes() == (tmp / "sim7.png").read_bytes()
    assert (tmp / "log3.png").read_bytes() == (tmp / "sim3.png").read_bytes()


def test_plot_of_a_log_without_its_map_asks_for_one(runs, tmp_path):
    path, log = runs["plain"]
    log[0] = {k: v for k, v in log[0].items() if k != "map"}
    bare = tmp_path / "bare.jsonl"
    bare.write_text("".join(json.dumps(r) + "\n" for r in log))
    result = RUNNER.invoke(main, ["plot", str(bare), "--trajectory", str(tmp_path / "t.png")])
    assert result.exit_code == 1 and "give --map MAP" in result.output
    result = RUNNER.invoke(main, ["plot", str(bare), "--trajectory", str(tmp_path / "t.png"), "--map", "office"])
    assert result.exit_code == 0, result.output


def test_a_broken_log_line_is_reported_at_its_line(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0.0, "type": "start", "mission": "M", "state": "A"}\n{"t": 1.0, "type": \n'
                   '{"t": 2.0, "type": "end"}\n')
    result = RUNNER.invoke(main, ["why", str(bad), "--at", "5"])
    assert result.exit_code == 1 and f"{bad}:2:" in result.output and "Traceback" not in result.output


def test_the_log_is_the_same_byte_for_byte_run_after_run(runs, tmp_path):
    plain, _ = runs["plain"]
    again, _ = sim(tmp_path, "again")
    assert again.read_bytes() == plain.read_bytes()


@pytest.fixture(scope="module")
def clapping(tmp_path_factory) -> Path:
    """The clapping scenario's log: people, a sound source, four motivations."""
    log = tmp_path_factory.mktemp("clapping") / "clapping.jsonl"
    assert CliRunner().invoke(main, ["sim", "--scenario", "clapping", "--quiet", "--log", str(log)]).exit_code == 0
    return log


def test_the_trajectory_knows_the_people_and_sound_sources_and_each_range_gets_its_axis(tmp_path, clapping):
    import struct

    from missionctl.report.plots import Recorder, plot_motivations

    rec = Recorder.of(json.loads(x) for x in clapping.read_text().splitlines())
    assert {p["name"] for p in rec.about["people"]} == {"person1", "person2", "person3"}
    assert rec.about["sounds"] == [{"source": "person3"}]
    assert rec.range_of("anger") == (0.0, 1.0)

    def height(png):  # the PNG header's image height
        return struct.unpack(">I", png.read_bytes()[20:24])[0]

    plot_motivations(rec, tmp_path / "shared.png")
    rec.about["ranges"]["anger"] = [0.0, 10.0]  # a motivation on a range of its own gets an axis of its own
    plot_motivations(rec, tmp_path / "split.png")
    assert height(tmp_path / "split.png") > height(tmp_path / "shared.png")


def test_no_legend_covers_the_map_or_the_states_names(tmp_path, monkeypatch, clapping):
    from matplotlib.figure import Figure

    from missionctl.deliberative.loaders import load_map
    from missionctl.report.plots import Recorder, plot_motivations, plot_trajectory
    from missionctl.resources import map_path

    drawn = []  # each saved figure's axes and legends, in pixels, as they were drawn
    save = Figure.savefig

    def saving(fig, *args, **kw):
        save(fig, *args, **kw)
        r = fig.canvas.get_renderer()
        drawn.append([(ax.get_window_extent(r), [t.get_window_extent(r) for t in ax.texts],
                       ax.get_legend().get_window_extent(r)) for ax in fig.axes if ax.get_legend()])

    monkeypatch.setattr(Figure, "savefig", saving)
    rec = Recorder.of(json.loads(x) for x in clapping.read_text().splitlines())
    plot_trajectory(rec, load_map(map_path(rec.about["map"])), tmp_path / "path.png")
    (axes, _, legend), = drawn.pop()
    assert not axes.overlaps(legend)  # beside the map: no wall, obstacle or place of it under the legend
    rec.about["ranges"]["anger"] = [0.0, 10.0]
    plot_motivations(rec, tmp_path / "split.png")
    panels = drawn.pop()
    assert len(panels) == 2
    for axes, names, legend in panels:  # the states' names along each panel's top stay readable
        assert names and not any(legend.overlaps(n) for n in names) and not axes.overlaps(legend)
