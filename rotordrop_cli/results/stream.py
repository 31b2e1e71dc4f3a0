"""Stream transient time histories into HDF5 in chunks (memory flat in run length).

Layout of ``/transient/history`` (one dataset per physical channel, each with ``units``,
``long_name`` and named dimensions; xarray reads it as is):

================================  =========================  =======
dataset                           dimensions                 units
================================  =========================  =======
``time`` (coordinate)             time                       s
``speed``                         time                       rad/s
``displacement``, ``velocity``    time, station, axis        m, m/s
``force_x`` ... ``race_speed``    time, aux_bearing          see AUX_CHANNELS
``amb_current_1`` ... ``amb_saturated``  time, amb_axis      see AMB_CHANNELS
``station``, ``axis``, ``aux_bearing``, ``amb_axis``  coordinates (numbers, "x"/"y", names)
``station_z``                     station                    m
``event_windows``                 event_window, window_edge  s
``event_window_reason``           event_window               (text)
================================  =========================  =======

``event_windows`` (thinned runs with event rows only): where the history is full-rate.

Every history dataset is chunked along time and Fletcher32-checksummed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import h5py
import numpy as np

from rotordrop_cli.results.layout import attach, coordinate, flag_attrs
from rotordrop_cli.results.transient import AMB_CHANNELS, AUX_CHANNELS


class PackedView:
    """Read-only (n, n_items, n_channels) view of per-channel datasets (the solver's packing)."""

    def __init__(self, datasets: Sequence[h5py.Dataset]) -> None:
        self.datasets = list(datasets)

    def __getitem__(self, key: Any) -> np.ndarray:
        if not isinstance(key, tuple):
            key = (key,)
        head, rest = key[:2], key[2:]
        cols = [np.asarray(d[head], dtype=float) for d in self.datasets]
        packed = np.stack(cols, axis=-1)
        return packed[(Ellipsis, *rest)] if rest else packed

    @property
    def shape(self) -> tuple[int, ...]:
        return (*self.datasets[0].shape, len(self.datasets))


class HistoryWriter:
    """Appends decimated output rows to resizable per-channel datasets under ``group``.

    ``append(t, speed, x, v, aux, amb)`` takes the solver's packed arrays: ``x``, ``v``
    (k, n_stations, 2), ``aux`` (k, n_aux, 8) in :data:`AUX_CHANNELS` order, ``amb``
    (k, n_axes, 5) in :data:`AMB_CHANNELS` order. ``t``, ``speed``, ``x`` are the
    datasets; ``aux`` and ``amb`` packed read views (``amb`` None without force-current
    AMB axes).
    """

    def __init__(
        self,
        group: h5py.Group,
        n_stations: int,
        n_aux: int,
        n_amb_axes: int = 0,
        chunk: int = 1024,
        *,
        aux_names: Sequence[str] | None = None,
        amb_axes: Sequence[str] | None = None,
        station_z: np.ndarray | None = None,
        check: Callable[[], None] | None = None,
    ):
        self.group = group
        self.check = check  # raises the file's write error (disk full) after each append
        self.n = 0
        g = group
        self.t = g.create_dataset(
            "time", shape=(0,), maxshape=(None,), chunks=(chunk,), dtype="f8", fletcher32=True
        )
        self.t.make_scale("time")
        self.t.attrs["units"] = "s"
        self.t.attrs["long_name"] = "simulated time"
        coordinate(g, "station", np.arange(1, n_stations + 1, dtype=np.int64), "1")
        if station_z is not None:
            zd = g.create_dataset("station_z", data=np.asarray(station_z, dtype=float))
            zd.attrs["units"] = "m"
            attach(g, zd, ("station",))
        coordinate(g, "axis", np.array(["x", "y"]))
        names = list(aux_names) if aux_names is not None else [f"aux{k + 1}" for k in range(n_aux)]
        coordinate(g, "aux_bearing", np.array(names, dtype=object))
        if n_amb_axes:
            axes = (
                list(amb_axes)
                if amb_axes is not None
                else [f"axis{k + 1}" for k in range(n_amb_axes)]
            )
            coordinate(g, "amb_axis", np.array(axes, dtype=object))

        def make(
            name: str, shape: tuple[int, ...], dims: tuple[str, ...], units: str, meaning: str
        ) -> h5py.Dataset:
            per_row = int(np.prod(shape, dtype=np.int64)) or 1
            rows = chunk if per_row <= 64 else max(64, chunk * 64 // per_row)  # chunks <~ 0.5 MB
            fixed = tuple(max(s, 1) for s in shape)
            dtype = "i1" if name in ("contact", "amb_saturated") else "f8"
            d = g.create_dataset(
                name,
                shape=(0, *shape),
                maxshape=(None, *(s if s else None for s in shape)),
                chunks=(min(rows, chunk), *fixed),
                dtype=dtype,
                fletcher32=True,
            )
            d.attrs["units"] = units
            d.attrs["long_name"] = meaning
            flag_attrs(d, name)
            attach(g, d, ("time", *dims))
            return d

        self.speed = make("speed", (), (), "rad/s", "spin speed")
        self.x = make(
            "displacement", (n_stations, 2), ("station", "axis"), "m", "lateral displacement"
        )
        self.v = make("velocity", (n_stations, 2), ("station", "axis"), "m/s", "lateral velocity")
        self.aux_channels = [
            make(name, (n_aux,), ("aux_bearing",), units, meaning)
            for name, units, meaning in AUX_CHANNELS
        ]
        self.amb_channels = (
            [
                make(name, (n_amb_axes,), ("amb_axis",), units, meaning)
                for name, units, meaning in AMB_CHANNELS
            ]
            if n_amb_axes
            else []
        )
        self.aux = PackedView(self.aux_channels)
        self.amb: PackedView | None = PackedView(self.amb_channels) if n_amb_axes else None

    def append(
        self,
        t: np.ndarray,
        speed: np.ndarray,
        x: np.ndarray,
        v: np.ndarray,
        aux: np.ndarray,
        amb: np.ndarray | None = None,
    ) -> None:
        k = len(t)
        if k == 0:
            return
        pairs: list[tuple[h5py.Dataset, np.ndarray]] = [
            (self.t, t),
            (self.speed, speed),
            (self.x, x),
            (self.v, v),
        ]
        aux = np.asarray(aux)
        pairs += [(d, aux[..., c]) for c, d in enumerate(self.aux_channels)]
        if self.amb_channels and amb is not None:
            amb = np.asarray(amb)
            pairs += [(d, amb[..., c]) for c, d in enumerate(self.amb_channels)]
        for d, val in pairs:
            d.resize(self.n + k, axis=0)
            d[self.n : self.n + k] = val
        self.n += k
        if self.check is not None:
            self.check()

    def write_event_windows(
        self,
        windows: np.ndarray,
        reasons: Sequence[str],
        not_kept: int = 0,
        budget_used: float = 0.0,
    ) -> None:
        """The full-rate segments of a thinned history (analyses/transient/event_rows.py):
        ``event_windows`` (n, 2) [start, end] in s, ``event_window_reason`` (n,) strings;
        attributes ``events_not_kept`` (events beyond the budget) and ``budget_used`` [s].
        Written once, at the end of the run (replaced if written again)."""
        g = self.group
        for name in ("event_windows", "event_window_reason"):
            if name in g:
                del g[name]
        w = np.asarray(windows, dtype=float).reshape(-1, 2)
        d = g.create_dataset("event_windows", data=w)
        d.attrs["units"] = "s"
        d.attrs["long_name"] = (
            "full-rate output segments [start, end]: rows every output_stride steps inside, "
            "every output_stride_after.stride-th step outside (after its time)"
        )
        d.attrs["events_not_kept"] = np.int64(not_kept)
        d.attrs["budget_used"] = float(budget_used)
        d.attrs["budget_used_units"] = "s"
        if "window_edge" not in g:
            coordinate(g, "window_edge", np.array(["start", "end"]))
        attach(g, d, ("event_window", "window_edge"))
        r = g.create_dataset(
            "event_window_reason", data=[str(x) for x in reasons], dtype=h5py.string_dtype()
        )
        r.attrs["long_name"] = (
            "why the segment is full-rate: start (before the thinning time), onset, force, "
            "drop, amb_event, load_step, blade_loss, end (joined by '+')"
        )
        r.attrs["units"] = "1"
        attach(g, r, ("event_window",))
        if self.check is not None:
            self.check()

    def channels(self) -> dict[str, h5py.Dataset]:
        """Every time-dimensioned dataset by name, in a fixed order (checkpoints copy them)."""
        ds = [self.t, self.speed, self.x, self.v, *self.aux_channels, *self.amb_channels]
        return {d.name.rsplit("/", 1)[-1]: d for d in ds}

    def rows(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """Rows ``start:stop`` of every channel, by name (as stored: a checkpoint segment)."""
        return {name: d[start:stop] for name, d in self.channels().items()}

    def append_rows(self, rows: dict[str, np.ndarray]) -> None:
        """Append rows given per channel (as :meth:`rows` returns them), e.g. the history
        of a checkpoint on resume; every channel must be given with the same length."""
        chans = self.channels()
        if set(rows) != set(chans):
            raise ValueError(f"history channels {sorted(rows)} differ from {sorted(chans)}")
        k = {len(v) for v in rows.values()}
        if len(k) != 1:
            raise ValueError("history channels of different lengths")
        n = k.pop()
        if n == 0:
            return
        for name, d in chans.items():
            d.resize(self.n + n, axis=0)
            d[self.n : self.n + n] = rows[name]
        self.n += n
        if self.check is not None:
            self.check()

    def tail(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The last ``n`` rows of (t, speed, displacement, packed aux)."""
        s = max(0, self.n - n)
        return self.t[s : self.n], self.speed[s : self.n], self.x[s : self.n], self.aux[s : self.n]
