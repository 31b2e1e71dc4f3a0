"""What a finished transient run reports: its energy balance and its result record.

:func:`energy_of` is the mechanical energy of a state (the audit's E), :func:`energy_audit`
the balance E(t) - E(0) - sum W of a run, :func:`summarize` the
:class:`~rotordrop_cli.results.transient.TransientResult` of a run (headline figures,
counters, the energy audit, the spin-down envelope and the drop assessment). ``run`` is
the driver's bookkeeping (:class:`rotordrop_cli.analyses.transient.driver._Run`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotordrop_cli.analyses.transient.assess import assessment_fields
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.results.transient import TransientResult


def energy_of(run: Any, st: Any) -> float:
    """E = 1/2 v'Mv + 1/2 q'K q - F_g'q + stored support and contact energy."""
    model = run.model
    base = run.loads.base.copy()
    base[model.pinned] = 0.0
    q, v = st.q, st.v
    return float(
        0.5 * v @ model.M @ v + 0.5 * q @ model.K @ q - base @ q
        + st.e_bearings[0] + st.e_amb[0] + st.e_contact[0]
    )  # fmt: skip


def energy_audit(run: Any, st: Any, e_start: float | None) -> dict[str, float]:
    """Terms of the energy balance and its residual E(t) - E(0) - sum W (absolute, and
    relative to the energy that moved: sum |W| + |E(0)| + |E(t)| + the kinetic energy at
    the end, which a free fall trades with gravity's potential while E stays ~0)."""
    acc = run.acc
    terms = {name: float(getattr(acc, name)[0]) for name in sk.ENERGY_TERMS}
    e0 = 0.0 if e_start is None else e_start
    e1 = energy_of(run, st) if e_start is not None else 0.0
    residual = e1 - e0 - sum(terms.values())
    kinetic = float(0.5 * st.v @ run.model.M @ st.v) if e_start is not None else 0.0
    scale = sum(abs(v) for v in terms.values()) + abs(e0) + abs(e1) + kinetic
    return {
        **terms,
        "e_start": e0,
        "e_end": e1,
        "residual": residual,
        "residual_rel": residual / scale if scale > 0 else 0.0,
    }


def _envelope_fields(run: Any) -> dict[str, np.ndarray]:
    """The spin-down envelope (stop_speed runs; analyses/transient/end_window.py)."""
    if run.end_window is None:
        nb = len(run.model.aux_bearings)
        z = np.zeros((0, nb))
        return {"envelope_force_max": z, "envelope_normal_mean": z, "envelope_contact": z,
                "envelope_whirl_ratio": z, "envelope_whirl_turns": z}  # fmt: skip
    return {f"envelope_{k}": v for k, v in run.end_window.envelope().items()}


def summarize(
    run: Any,
    st: Any,
    status: str,
    message: str,
    wall: float,
    energy: dict[str, float],
    check: Any = None,
) -> TransientResult:
    """The run's headline figures, energy audit, envelope and drop assessment; ``check``:
    the reduced model's :class:`~.reduced.ReductionCheck` (None: the full model)."""
    model, opt, acc = run.model, run.opt, run.acc
    clearance = np.array([a.clearance for a in model.aux_bearings])
    race_max = acc.race_max.copy()
    amb_peak = np.zeros(len(run.ambs.names))
    if run.history is not None and run.history.amb is not None and run.history.n:
        amb_peak = np.abs(run.history.amb[:, :, 3]).max(axis=0)
    assessed = assessment_fields(
        run.drop, status, model, run.asmt, run.aux, race_max, energy["residual_rel"]
    )
    first = acc.t_first.copy()
    first[first < 0] = np.nan
    c = run.cnt
    return TransientResult(
        status=status,
        message=message,
        method=opt.method,
        dt=opt.dt,
        t_reached=float(st.t[0]),
        aux_names=tuple(a.name for a in model.aux_bearings),
        aux_stations=np.array([a.station for a in model.aux_bearings], dtype=int),
        clearance=clearance,
        peak_force=acc.peak.copy(),
        peak_time=acc.t_peak.copy(),
        max_radius=acc.r_max.copy(),
        max_penetration=acc.delta_max.copy(),
        first_contact=first,
        impacts=acc.impacts.astype(int),
        friction_energy=acc.e_friction.copy(),
        final_speed=float(st.omega[0]),
        race_speed_max=race_max,
        amb_axes=run.ambs.names,
        amb_capacity=run.ambs.capacity,
        amb_bias_p=run.ambs.bias_p,
        amb_bias_n=run.ambs.bias_n,
        amb_ks=run.ambs.ks,
        amb_ki=run.ambs.ki,
        amb_peak_force=amb_peak,
        steps=int(c.steps[0]),
        newton_iterations=int(c.newton_total[0]),
        newton_max_iterations=int(c.newton_max[0]),
        halvings=run.halvings,
        factorizations=run.factorizations,
        rk4_substeps=run.rk4_substeps,
        wall_time=wall,
        energy_terms=tuple(energy),
        energy=np.array(list(energy.values())),
        energy_residual=float(energy["residual_rel"]),
        friction_impulse=float(acc.friction_impulse[0]),
        drag_impulse=float(acc.drag_impulse[0]),
        **_envelope_fields(run),
        **_step_fields(run, st),
        event_windows=0 if run.events is None else len(run.events.windows),
        events_not_kept=0 if run.events is None else run.events.not_kept,
        **assessed,
        **_reduction_fields(run, check),
    )


def _reduction_fields(run: Any, check: Any) -> dict[str, Any]:
    """Size and frequency check of a reduced model (README "Reduced model")."""
    if check is None:
        return {}
    m = run.model
    warn = check.warning(m.cutoff)
    return {
        "reduced_dofs": int(m.n_dof),
        "reduction_boundary": int(m.n_boundary),
        "reduction_modes": int(m.n_modes),
        "reduction_cutoff": float(m.cutoff),
        "reduction_check_hz": np.asarray(check.full_hz, dtype=float),
        "reduction_error": float(check.max_error),
        "reduction_warnings": () if warn is None else (warn,),
    }


def _step_fields(run: Any, st: Any) -> dict[str, Any]:
    """Simulated time at each step ratio (dt x 2^j) and the number of step changes."""
    ratios = [1 << j for j in range(run.opt.max_ratio.bit_length())]
    steps = dict(run.ratio_steps) if run.ratio_steps else {1: round(float(st.t[0]) / run.opt.dt)}
    return {
        "step_ratio": np.array(ratios, dtype=int),
        "step_ratio_time": np.array([steps.get(r, 0) * run.opt.dt for r in ratios]),
        "dt_changes": int(run.dt_changes),
    }
