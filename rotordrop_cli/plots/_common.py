"""Shared plot helpers: figure/axes creation, units, titles, label spacing, saving."""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from pathlib import Path

import numpy as np
from matplotlib import pyplot as plt
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure, SubFigure
from matplotlib.font_manager import FontProperties
from matplotlib.text import Annotation, Text
from matplotlib.textpath import TextToPath
from matplotlib.transforms import Bbox

from rotordrop_cli.results.atomic import atomic_output
from rotordrop_cli.results.units_out import UnitSystem, label, show

RAD_S_TO_RPM = 60.0 / (2.0 * np.pi)
RAD_S_TO_HZ = 1.0 / (2.0 * np.pi)
DPI = 150

STEEL = "#9aa5b1"
EDGE = "#2b2f33"
MASS = "#e8913a"
DISK = "#1f4e9c"
BEARING = "#2c7a2c"
AMB_COLOR = "#7b3fa0"
AUX = "#b22222"
SUPPORT_MARKERS = {"bearing": "^", "rigid": "^", "amb": "s", "constraint": "X"}
SUPPORT_COLORS = {"bearing": BEARING, "rigid": BEARING, "amb": AMB_COLOR, "constraint": "k"}


def new_axes(ax: Axes | None, figsize: tuple[float, float]) -> tuple[Figure, Axes]:
    """Return (figure, axes): a new constrained-layout figure when ``ax`` is None."""
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        return fig, fig.add_subplot()
    return root_figure(ax), ax


def root_figure(ax: Axes) -> Figure:
    """The top-level :class:`Figure` holding ``ax`` (also inside sub-figures)."""
    fig = ax.figure
    while isinstance(fig, SubFigure):
        fig = fig.figure
    assert isinstance(fig, Figure)
    return fig


_TEXT_PATH = TextToPath()


def text_width(text: str, size: float) -> float:
    """Width of one line of ``text`` in points at font ``size`` (default font, measured)."""
    w, _, _ = _TEXT_PATH.get_text_width_height_descent(text, FontProperties(size=size), False)
    return float(w)


def _greedy(parts: list[str], size: float, width_pt: float) -> list[str]:
    lines, cur = [], ""
    for p in parts:
        if cur and text_width((cur + p).rstrip(), size) > width_pt:
            lines.append(cur.rstrip())
            cur = p.lstrip()
        else:
            cur += p
    lines.append(cur.rstrip())
    return lines


def wrap(text: str, size: float, width_pt: float) -> str:
    """``text`` with every line wider than ``width_pt`` broken (measured widths): after
    '; ', ' \u2014 ' or ', ' where possible, else at spaces."""
    out: list[str] = []
    for line in text.split("\n"):
        if text_width(line, size) <= width_pt:
            out.append(line)
            continue
        for piece in _greedy(re.split(r"(?<=; )|(?<=, )|(?= \u2014 )", line), size, width_pt):
            if text_width(piece, size) <= width_pt:
                out.append(piece)
            else:
                out += _greedy(re.split(r"(?<= )", piece), size, width_pt)
    return "\n".join(out)


def set_title(ax: Axes, title: str | None, what: str, detail: str = "") -> None:
    """Two-line title: 'machine - what' and an optional smaller detail line.

    Lines are wrapped to the room from the axes' left edge to the figure's right edge,
    so a long machine name never runs off the figure.
    """
    head = f"{title} \u2014 {what}" if title else what[:1].upper() + what[1:]
    text = head + (f"\n{detail}" if detail else "")
    fig = root_figure(ax)
    x0 = ax.get_position().x0 if ax.get_subplotspec() is not None else 0.1
    if ax.get_aspect() != "auto":  # a fixed-aspect box shrinks and is centred by the layout
        x0 = max(x0, 0.25)
    room = fig.get_figwidth() * 72.0 * (1.0 - min(max(x0, 0.14), 0.5)) - 30.0
    ax.set_title(wrap(text, 11, room), fontsize=11, loc="left")


def grid(ax: Axes, log: bool = False) -> None:
    """Major grid (and a faint minor grid on log axes)."""
    ax.grid(True, which="major", alpha=0.45, linewidth=0.7)
    if log:
        ax.grid(True, which="minor", alpha=0.15, linewidth=0.5)


def axial_unit(length_m: float) -> tuple[str, float]:
    """Display unit for axial positions: (name, factor from m)."""
    return ("mm", 1e3) if length_m <= 2.5 else ("m", 1.0)


def spaced(
    xs: Sequence[float], min_dx: float, priority: Sequence[bool | int] | None = None
) -> list[int]:
    """Indices of ``xs`` that can be labelled at least ``min_dx`` apart.

    Items of the highest priority level are placed first, then the next level, each
    greedily left to right (``priority`` True/False is levels 1/0).
    """
    xs = np.asarray(xs, dtype=float)
    pri = np.zeros(len(xs), int) if priority is None else np.asarray(priority, dtype=int)
    kept: list[int] = []
    for level in sorted(set(pri.tolist()), reverse=True):
        group = np.flatnonzero(pri == level)
        for i in group[np.argsort(xs[group], kind="stable")]:
            if all(abs(xs[i] - xs[j]) >= min_dx for j in kept):
                kept.append(int(i))
    return sorted(kept, key=lambda i: (xs[i], i))


def stagger(xs: Sequence[float], widths: Sequence[float]) -> list[int]:
    """Row index (0, 1, 2 ...) per label so that labels of ``widths`` in one row do not overlap."""
    rows: list[list[int]] = []
    out = [0] * len(xs)
    for i in np.argsort(np.asarray(xs, dtype=float), kind="stable"):
        for r, row in enumerate(rows):
            if all(abs(xs[i] - xs[j]) >= (widths[i] + widths[j]) / 2 for j in row):
                row.append(int(i))
                out[i] = r
                break
        else:
            rows.append([int(i)])
            out[i] = len(rows) - 1
    return out


def natural_spline(x: np.ndarray, y: np.ndarray, xf: np.ndarray) -> np.ndarray:
    """Natural cubic spline through (x, y) (x increasing, >= 3 points) evaluated at ``xf``.

    Zero second derivative at both ends; the interior second derivatives m solve
    h_(i-1) m_(i-1) + 2 (h_(i-1) + h_i) m_i + h_i m_(i+1) = 6 (d_i - d_(i-1)), d_i the
    slope of interval i (the spline of ``scipy.interpolate.CubicSpline(bc_type="natural")``,
    without importing scipy for a plot).
    """
    x, y, xf = (np.asarray(a, dtype=float) for a in (x, y, xf))
    h = np.diff(x)
    d = np.diff(y) / h
    n = len(x)
    m = np.zeros(n)
    if n > 2:
        T = np.diag(2.0 * (h[:-1] + h[1:])) + np.diag(h[1:-1], 1) + np.diag(h[1:-1], -1)
        m[1:-1] = np.linalg.solve(T, 6.0 * np.diff(d))
    i = np.clip(np.searchsorted(x, xf, side="right") - 1, 0, n - 2)
    a, b, hi = xf - x[i], x[i + 1] - xf, h[i]
    return (
        (m[i] * b**3 + m[i + 1] * a**3) / (6.0 * hi)
        + (y[i] / hi - m[i] * hi / 6.0) * b
        + (y[i + 1] / hi - m[i + 1] * hi / 6.0) * a
    )


def smooth_curve(z: np.ndarray, y: np.ndarray, per_node: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """Natural cubic spline through nodal values, for drawing a beam deflection line.

    Natural end conditions are zero curvature (zero moment) at free ends. Nodes
    sharing one z (coupled shafts) split the curve into runs, joined by the jump.
    """
    z, y = np.asarray(z, dtype=float), np.asarray(y, dtype=float)
    cuts = np.flatnonzero(np.diff(z) <= 0) + 1
    zs, ys = [], []
    for zr, yr in zip(np.split(z, cuts), np.split(y, cuts), strict=True):
        if len(zr) >= 3:
            zf = np.linspace(zr[0], zr[-1], per_node * len(zr))
            zs.append(zf)
            ys.append(natural_spline(zr, yr, zf))
        else:
            zs.append(zr)
            ys.append(yr)
    return np.concatenate(zs), np.concatenate(ys)


def feature_stations(model: object) -> set[int]:
    """Deck stations (1-based) of bearings, AMBs, auxiliary bearings and disks: labelled first."""
    st = {b.station for b in getattr(model, "bearings", ())}
    st |= {a.station for a in getattr(model, "ambs", ())}
    st |= {a.station for a in getattr(model, "aux_bearings", ())}
    station_node = getattr(model, "station_node", None)
    if station_node is not None:
        for n in getattr(model, "disk_nodes", ()):
            hit = np.flatnonzero(np.asarray(station_node) == n)
            if len(hit):
                st.add(int(hit[0]) + 1)
    return st


def station_axis_of(ax: Axes, model: object, station_z: np.ndarray, scale: float) -> None:
    """:func:`station_axis` with the model's auxiliary-bearing stations kept first, then its
    other features (bearings, AMBs, disks) and the ends."""
    aux = {a.station for a in getattr(model, "aux_bearings", ())}
    station_axis(ax, station_z, scale, priority=feature_stations(model), first=aux)


def station_axis(
    ax: Axes,
    station_z: np.ndarray,
    scale: float,
    label: str = "station",
    priority: Collection[int] = (),
    first: Collection[int] = (),
) -> None:
    """Secondary x axis on top with deck station numbers (thinned when crowded).

    Stations in ``first`` (1-based, e.g. the auxiliary bearings) are kept before all
    others, then the first and last stations and those in ``priority``.
    """
    z = np.asarray(station_z, dtype=float) * scale
    span = float(np.ptp(z)) or 1.0
    n = len(z)
    min_dx = span / (60.0 if n <= 60 else 40.0)
    levels = [2 if i + 1 in first else int(i in (0, n - 1) or i + 1 in priority) for i in range(n)]
    keep = spaced(z, min_dx, priority=levels)
    top = ax.secondary_xaxis("top")
    top.set_xticks(z[keep], [str(i + 1) for i in keep], fontsize=6)
    top.tick_params(axis="x", length=2, pad=1)
    top.set_xlabel(label, fontsize=8)


def fmt_k(k: float, units: UnitSystem = "si") -> str:
    """Stiffness [N/m] as '1.0e7 N/m' (plain digits between 0.01 and 1e4); US in lbf/in."""
    k, name = show(k, "stiffness", units), label("stiffness", units)
    if 1e-2 <= abs(k) < 1e4:
        return f"{k:.3g} {name}"
    mant, exp = f"{k:.1e}".split("e")
    return f"{mant}e{int(exp)} {name}"


def save(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as PNG at 150 dpi atomically, close it and return the path.

    The PNG is written under a temporary name and renamed into place: a killed or failed
    write (disk full: :class:`~rotordrop_cli.results.errors.ResultsWriteError`) never
    leaves a truncated PNG under ``path``. Every figure of rotordrop is written here.
    """
    path = Path(path)
    try:
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=DPI, format="png")
    finally:
        plt.close(fig)
    return path


def declutter(
    ax: Axes,
    labels: Sequence[Annotation],
    candidates: Sequence[tuple[float, float, str]],
    avoid: Sequence[tuple[float, float]] = (),
    avoid_texts: Sequence[Artist] = (),
    marker_pt: float = 6.0,
) -> list[bool]:
    """Place each annotation (in order) at the first candidate offset that overlaps nothing.

    ``candidates`` are (dx, dy [points], ha). A position is free when the label's text box
    lies inside the axes and overlaps no label placed before it, no artist of
    ``avoid_texts`` and no marker at the data points ``avoid`` (a square of half-width
    ``marker_pt`` each).
    Layout is run first so that sizes are those of the saved figure. Returns, per label,
    whether a free position was found; a label without one is removed.
    """
    fig = root_figure(ax)
    if not hasattr(fig.canvas, "get_renderer"):
        FigureCanvasAgg(fig)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
    frame = ax.get_window_extent(renderer)
    scale = fig.dpi / 72.0
    taken = [t.get_window_extent(renderer) for t in avoid_texts]
    for x, y in avoid:
        px, py = ax.transData.transform((x, y))
        half = marker_pt * scale
        taken.append(Bbox([[px - half, py - half], [px + half, py + half]]))
    found: list[bool] = []
    for ann in labels:
        ok = False
        for dx, dy, ha in candidates:
            ann.xyann = (dx, dy)
            ann.set_horizontalalignment(ha)
            ann.update_positions(renderer)
            box = Text.get_window_extent(ann, renderer).expanded(1.04, 1.1)
            inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0
            inside = inside and box.y1 <= frame.y1
            if inside and not any(box.overlaps(b) for b in taken):
                taken.append(box)
                ok = True
                break
        if not ok:
            ann.remove()
        found.append(ok)
    return found
