"""Spin-down plots (plots/spindown.py): one smoke test per plot on a real short spin-down,
the critical speeds read off the map, the whirl classes of the envelope, the wiring into
write_transient_plots."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from rotordrop_cli import runner
from rotordrop_cli.deck import load_deck
from rotordrop_cli.deck.loader import LoadedDeck, parse_deck
from rotordrop_cli.plots import write_transient_plots
from rotordrop_cli.plots.spindown import (
    critical_speeds_on_contact,
    plot_spindown_envelope,
    plot_spindown_speed,
    plot_spindown_temperature,
    retainer_stiffness,
    whirl_classes,
)
from rotordrop_cli.results.types import CriticalSpeedMapResult

DECK = Path(__file__).resolve().parent.parent / "decks" / "scenarios" / "nedo_spindown.toml"
RPM = math.pi / 30
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def spindown(tmp_path_factory: pytest.TempPathFactory):  # noqa: ANN201
    """The shortened spin-down of tests/test_spindown.py (6000 rpm, J 5e-4: ~0.55 s) with
    a rotating race on bearing 1 and a small critical speed map."""
    d = load_deck(DECK).deck.model_dump(mode="json", exclude_none=True)
    an = d["analyses"]
    for name in list(an):
        if name not in ("static", "transient", "critical_speed_map"):
            del an[name]
    an["critical_speed_map"].update(n_points=12, mode_shape_stiffness=[], n_free_free=1)
    tr = an["transient"]
    tr["t_end"] = 2.0
    tr["speed_tolerance"] = 0.01  # the light rotor: 1e-3 would refactor ~3000 times
    tr["speed"].update(start=6000 * RPM, polar_inertia=5e-4)
    tr["output_stride_after"] = {"time": 0.1, "stride": 100}
    d["aux_bearings"][0]["race"] = {"inertia": 2e-5, "drag_torque": 0.02}
    text = tomli_w.dumps(d)
    loaded = LoadedDeck(
        parse_deck(text, "toml", "spin"), text, "spin", hashlib.sha256(text.encode()).hexdigest()
    )
    path = tmp_path_factory.mktemp("spin") / "spin.h5"
    return runner.run(loaded, path)


def test_critical_speeds_interpolate_the_map() -> None:
    """A map with two modes w = sqrt(k / m) and 2 sqrt(k / m): log interpolation is exact."""
    k = np.logspace(5, 9, 9)
    w = np.sqrt(k / 25.0)
    cmap = CriticalSpeedMapResult(
        stiffness=k,
        critical_speeds=np.stack([w, 2 * w, np.full_like(w, np.nan)], axis=1),
        stations=np.array([7, 20]),
        free_free=np.zeros(0),
        node_z=np.zeros(0),
        free_free_shapes=np.zeros((0, 0)),
        shape_stiffness=np.zeros(0),
        shapes=np.zeros((0, 3, 0)),
        shape_speeds=np.zeros((0, 3)),
    )
    got = critical_speeds_on_contact(cmap, 3.3e7)
    np.testing.assert_allclose(got, [math.sqrt(3.3e7 / 25), 2 * math.sqrt(3.3e7 / 25)], 1e-12)
    assert critical_speeds_on_contact(cmap, 1e12).size == 0  # outside the map
    assert critical_speeds_on_contact(cmap, float("nan")).size == 0


def test_envelope_is_recorded_and_classified(spindown) -> None:  # noqa: ANN001
    r = spindown.transient
    n = len(r.envelope_time)
    assert n >= 15  # blocks of ~25-40 ms over ~0.55 s
    assert r.envelope_force_max.shape == (n, 2)
    assert np.all(np.diff(r.envelope_time) > 0) and r.envelope_time[-1] == r.t_reached
    assert np.all(np.diff(r.envelope_speed) < 0)  # coasting down
    # the largest block peak is the run's peak force (both full rate)
    np.testing.assert_allclose(r.envelope_force_max.max(axis=0), r.peak_force, rtol=1e-12)
    cls = whirl_classes(r, 0)
    assert cls.shape == (n,) and set(cls.tolist()) <= {0, 1, 2, 3}
    assert retainer_stiffness(spindown.model, 0) == 1e7


def test_speed_plot(spindown) -> None:  # noqa: ANN001
    crit = critical_speeds_on_contact(
        spindown.results["critical_speed_map"], retainer_stiffness(spindown.model, 0)
    )
    assert len(crit) >= 2  # rigid-body modes on 1e7 N/m: 130 and 240 Hz (decks/nedo.toml)
    assert crit[0] / (2 * math.pi) == pytest.approx(130.4, rel=0.02)
    # both above this run's 6000 rpm: not drawn; one at 3000 rpm is, with its passing time
    ax = plot_spindown_speed(spindown.model, spindown.history, crit).axes[0]
    assert not any("critical speeds" in line.get_label() for line in ax.lines)
    fig = plot_spindown_speed(spindown.model, spindown.history, np.array([3000 * RPM]))
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert "shaft \u03a9" in labels and "race, aux 1 (NDE)" in labels
    assert any("critical speeds" in x for x in labels)
    assert "passes 3000 rpm at" in ax.get_title(loc="left") + ax.get_title()
    assert ax.get_ylabel() == "speed [rpm]"


def test_envelope_plot(spindown) -> None:  # noqa: ANN001
    fig = plot_spindown_envelope(spindown.model, spindown.transient, 1, None, 127.3)
    top, bot = fig.axes[:2]
    assert top.get_xlim()[0] > top.get_xlim()[1]  # high speed on the left
    assert "spin-down envelope at aux 2 (DE)" in top.get_title(loc="left") + top.get_title()
    assert bot.get_ylabel().startswith("whirl / spin")


def test_temperature_plot(spindown) -> None:  # noqa: ANN001
    r = spindown.transient
    assert r.temperature_time.size >= 2
    peak = float(r.temperature.max())
    fig = plot_spindown_temperature(spindown.model, r, spindown.history, peak + 1.0)
    ax = fig.axes[0]
    assert len(ax.lines) == 2 * 2 + 1  # hottest node and inner race per bearing, the limit
    assert ax.get_ylabel() == "temperature [\u00b0C]"
    assert f"max {peak:.1f} \u00b0C" in ax.get_title(loc="left") + ax.get_title()
    far = plot_spindown_temperature(spindown.model, r, spindown.history, 1e4).axes[0]
    assert len(far.lines) == 4  # a far limit is only named
    assert "limit 10000 \u00b0C" in far.get_title(loc="left") + far.get_title()


def test_written_with_the_drop_plots(spindown, tmp_path: Path) -> None:  # noqa: ANN001
    out = spindown
    paths = write_transient_plots(
        out.model,
        out.transient,
        out.history,
        tmp_path,
        "s",
        static=out.static,
        critical_map=out.results["critical_speed_map"],
        temperature_limit=150.0,
    )
    names = {p.name for p in paths}
    assert {"s_spindown_speed.png", "s_aux1_spindown.png", "s_aux2_spindown.png"} <= names
    assert "s_spindown_temperature.png" in names
    assert all(p.read_bytes()[:8] == PNG for p in paths)
    assert not list(tmp_path.glob("*.tmp*"))  # atomic save: no temporary left
