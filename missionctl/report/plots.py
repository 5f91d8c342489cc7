"""Plots of a run: motivations over time (the paper's Fig. 7) and the trajectory (Fig. 3).

A ``Recorder`` keeps what the plots need from a run's records: as the run goes
(a listener on the event stream) or afterwards, from its log (``missionctl plot``),
and both ways draw the same figure, since a listener takes each event as the
log line it becomes. The ``start`` record says the mission's motivations and
the thresholds its conditions compare them with; samples, transitions and
plans give the curves, the state bands and the planned paths. The drawing
happens after the run, with matplotlib's non-interactive backend, imported
only here.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from missionctl.events import Event
from missionctl.report.record import as_record

_COLORS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive"]


@dataclass
class Recorder:
    """Keeps what the plots need: the run's header, samples, state changes, plans."""

    about: dict[str, Any] = field(default_factory=dict)  # the start record
    samples: list[dict[str, Any]] = field(default_factory=list)
    states: list[tuple[float, str]] = field(default_factory=list)
    plans: list[list[list[float]]] = field(default_factory=list)
    said: list[tuple[float, str]] = field(default_factory=list)
    end: float = 0.0

    def __call__(self, e: Event) -> None:
        self.take(as_record(e))

    def take(self, r: dict[str, Any]) -> None:
        """One record, as the log has it."""
        kind, t = r["type"], r["t"]
        if kind == "sample":
            self.samples.append(r)
        elif kind == "start":
            self.about = r
            self.states.append((t, r["state"]))
        elif kind == "transition":
            self.states.append((t, r["to"]))
        elif kind == "plan":
            self.plans.append([r["start"], *r["waypoints"]])
        elif kind == "say":
            self.said.append((t, r["text"]))
        elif kind == "end":
            self.end = t

    @classmethod
    def of(cls, records: Iterable[dict[str, Any]]) -> Recorder:
        rec = cls()
        for r in records:
            rec.take(r)
        return rec

    @property
    def motivations(self) -> list[str]:
        """The motivations in declaration order: the start record's, else a log's first sample's."""
        names = self.about.get("motivations") or (self.samples[0]["motivations"] if self.samples else {})
        return list(names)

    @property
    def thresholds(self) -> dict[str, list[float]]:
        return self.about.get("thresholds") or {}

    def range_of(self, name: str) -> tuple[float, float]:
        """A motivation's declared range (the start record's; a log without it: 0 .. 1, the default)."""
        lo, hi = (self.about.get("ranges") or {}).get(name, (0.0, 1.0))
        return float(lo), float(hi)

    def title(self, what: str) -> str:
        """``no_helpers (seed 1): motivational variables``, from what the log says about the run."""
        a = self.about
        if a.get("scenario"):
            return f"{a['scenario']} (seed {a.get('seed')}): {what}"
        return f"{a.get('mission', 'run')}: {what}"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_motivations(rec: Recorder, path: Path | str) -> None:
    """The paper's Fig. 7: each motivation over time, its thresholds dashed, the states as bands.

    Motivations that share a range share one axis, as in the paper; a mission
    whose motivations have different ranges gets one axis each, on its own range.
    """
    plt = _pyplot()
    names = rec.motivations
    groups: dict[tuple[float, float], list[str]] = {}
    for name in names:
        groups.setdefault(rec.range_of(name), []).append(name)
    fig, axes = plt.subplots(len(groups) or 1, 1, figsize=(10, 5.2 if len(groups) <= 1 else 2.2 + 1.8 * len(groups)),
                             dpi=110, sharex=True, squeeze=False)
    ts = [s["t"] for s in rec.samples]
    limits = rec.thresholds
    for ax, ((lo, hi), members) in zip(axes[:, 0], groups.items() or [((0.0, 1.0), [])]):
        lo, hi = _drawn_range(lo, hi, [s["motivations"][n] for s in rec.samples for n in members])
        for name in members:
            color = _COLORS[names.index(name) % len(_COLORS)]
            ax.plot(ts, [s["motivations"][name] for s in rec.samples], color=color, lw=1.8, label=name)
            for th in sorted(limits.get(name, ())):
                ax.axhline(th, color=color, ls="--", lw=0.8, alpha=0.7)
        _state_bands(ax, rec, lo, hi)
        ax.set_ylim(*_limits(lo, hi))
        ax.set_ylabel("activation")
        if not members:  # a mission without motivations has no legend to show
            continue
        if len(groups) <= 1:  # below the axis, in a row, as the paper's
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=len(members), fontsize=8,
                      frameon=False)
        else:  # beside each axis: above it are the states' names
            ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=8, frameon=False)
    ax = axes[-1, 0]
    ax.set_xlim(0, max(rec.end, ts[-1] if ts else 1))
    ax.set_xlabel("mission time (s)")
    axes[0, 0].set_title(rec.title("motivational variables"))
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _limits(lo: float, hi: float, above: float = 0.12) -> tuple[float, float]:
    """An axis for a range: 2 % below it, ``above`` of it above (room for the states' names)."""
    span = (hi - lo) or 1.0
    return lo - 0.02 * span, hi + above * span


#: the widest range an axis is drawn on: beyond it matplotlib's transforms overflow (0 .. 1.7e308 is declarable)
_DRAWABLE = 1e300


def _drawn_range(lo: float, hi: float, values: list[float]) -> tuple[float, float]:
    """The range an axis shows: the motivation's own, or, where that is too wide to draw, what it took."""
    if max(abs(lo), abs(hi)) < _DRAWABLE:
        return lo, hi
    return min(values, default=0.0), max(values, default=1.0)


def _state_bands(ax: Any, rec: Recorder, lo: float = 0.0, hi: float = 1.0) -> None:
    cmap: dict[str, str] = {}
    palette = ["#e8eef7", "#f7efe4", "#e9f5e9", "#f6e6ee", "#eeeaf7", "#f4f4df", "#e3f3f3", "#f1e4e0"]
    spans = rec.states + [(rec.end, "")]
    for (t0, state), (t1, _) in zip(spans, spans[1:]):
        color = cmap.setdefault(state, palette[len(cmap) % len(palette)])
        ax.axvspan(t0, t1, ymin=0, ymax=1, color=color, lw=0, zorder=0)
        if t1 - t0 > 0.03 * max(rec.end, 1):
            ax.text((t0 + t1) / 2, _limits(lo, hi, 0.07)[1], state, ha="center", va="center", fontsize=7,
                    rotation=0, clip_on=True,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.7, "pad": 1})


def plot_trajectory(rec: Recorder, floor_map: Any, path: Path | str) -> None:
    """The paper's Fig. 3: walls and furniture, planned paths, true and believed trajectories."""
    plt = _pyplot()
    from missionctl.deliberative.plot import _fill

    minx, miny, maxx, maxy = floor_map.bounds()
    w = 11.0
    h = max(3.0, w * (maxy - miny) / max(maxx - minx, 1e-6) + 1.0)
    w += 1.6  # the legend's column
    fig, ax = plt.subplots(figsize=(w, h), dpi=110)
    _fill(ax, floor_map.solid, color="0.25")  # every wall and obstacle, holes left open
    for name, p in floor_map.places.items():
        ax.plot(p.x, p.y, marker=".", color="0.5", ms=3)
        ax.annotate(name, (p.x, p.y), fontsize=5, color="0.4", xytext=(2, 2), textcoords="offset points")
    for i, plan in enumerate(rec.plans):
        xs, ys = zip(*plan)
        ax.plot(xs, ys, color="tab:green", lw=1.0, ls="--", marker="o", ms=2.5,
                label="planned paths" if i == 0 else None)
    _people_and_sounds(ax, rec)
    if rec.samples:
        ax.plot([s["pose"][0] for s in rec.samples], [s["pose"][1] for s in rec.samples], color="tab:blue",
                lw=1.4, label="true trajectory")
        ax.plot([s["belief"][0] for s in rec.samples], [s["belief"][1] for s in rec.samples], color="tab:red",
                lw=1.0, ls=":", label="believed trajectory")
        first, last = rec.samples[0]["pose"], rec.samples[-1]["pose"]  # as lists: a coordinate may be null
        ax.plot([first[0]], [first[1]], marker="s", color="k", label="start")
        ax.plot([last[0]], [last[1]], marker="*", color="k", ms=9, label="end")
    ax.set_aspect("equal")
    ax.set_xlim(minx - 0.5, maxx + 0.5)
    ax.set_ylim(miny - 0.5, maxy + 0.5)
    ax.set_title(rec.title("trajectory"))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize=7)  # beside the map, not on it
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _people_and_sounds(ax: Any, rec: Recorder) -> None:
    """The simulated people (a disc where they stand or start, their walk dotted) and the sound sources (stars)."""
    from matplotlib.patches import Circle

    where: dict[str, list[float]] = {}
    for i, person in enumerate(rec.about.get("people") or []):
        route = person["route"]
        where[person["name"]] = route[0]
        ax.add_patch(Circle(route[0], 0.25, color="tab:purple", alpha=0.6, lw=0,
                            label="people" if i == 0 else None))
        ax.annotate(person["name"], route[0], fontsize=5, color="tab:purple", xytext=(3, -7),
                    textcoords="offset points")
        if len(route) > 1:
            xs, ys = zip(*[*route, route[0]])
            ax.plot(xs, ys, color="tab:purple", lw=0.8, ls=":")
    for i, sound in enumerate(rec.about.get("sounds") or []):
        at = sound.get("at") or where.get(sound.get("source", ""))
        if at is not None:
            ax.plot(*at, marker="*", color="tab:orange", ms=11, mec="k", mew=0.4,
                    label="sound sources" if i == 0 else None)
