"""Result of the drop transient: headline figures (the time histories are streamed to HDF5)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: per-auxiliary-bearing output channels in the order of the solver's packed rows
#: (n_out, n_aux, 8): (name of the ``/transient/history`` dataset, units, meaning)
AUX_CHANNELS: tuple[tuple[str, str, str], ...] = (
    ("force_x", "N", "contact force on the shaft, x (normal + friction)"),
    ("force_y", "N", "contact force on the shaft, y (normal + friction)"),
    ("normal_force", "N", "normal contact force magnitude"),
    ("friction_force", "N", "friction force magnitude"),
    ("slip_velocity", "m/s", "slip velocity at the contact"),
    ("penetration", "m", "radial penetration into the contact (0 when free)"),
    ("contact", "1", "1 in contact, 0 free"),
    ("race_speed", "rad/s", "inner-race speed (0 for a fixed race)"),
)
#: per force-current AMB axis channels in the order of the solver's packed rows (n_out, n_axes, 5)
AMB_CHANNELS: tuple[tuple[str, str, str], ...] = (
    ("amb_current_1", "A", "coil current i1 = i_b,p - i_c"),
    ("amb_current_2", "A", "coil current i2 = i_b,n + i_c"),
    ("amb_control_current", "A", "control current i_c"),
    ("amb_force", "N", "AMB force on the rotor along the axis"),
    ("amb_saturated", "1", "1 when a coil is clipped at 0 or i_limit"),
)
#: packed column names (solver side)
AUX_COLUMNS = tuple(c[0] for c in AUX_CHANNELS)
AMB_COLUMNS = tuple(c[0] for c in AMB_CHANNELS)


@dataclass(frozen=True)
class TransientResult:
    """Headline figures of a drop transient, per auxiliary bearing where an array.

    ``status`` is "ok", "diverged" (radial motion beyond the stated limit or
    non-finite), "newton_failed" (no convergence after all step halvings) or
    "interrupted". ``whirl_direction`` is +1 forward, -1 backward, 0 no whirl (less
    than one full turn about the bearing centre over the final window).
    """

    status: str
    message: str
    method: str
    dt: float
    t_reached: float
    aux_names: tuple[str, ...]
    aux_stations: np.ndarray
    clearance: np.ndarray
    peak_force: np.ndarray
    peak_time: np.ndarray
    max_radius: np.ndarray
    max_penetration: np.ndarray
    first_contact: np.ndarray  # NaN when never in contact
    impacts: np.ndarray
    friction_energy: np.ndarray
    whirl_direction: np.ndarray
    whirl_ratio: np.ndarray  # whirl / spin angle travelled since the whirl onset (else over
    # the final window), from the exact per-step angles (kernels/drop_stats.py)
    final_radius: np.ndarray  # mean orbit radius over the final window (full rate)
    final_speed: float
    whirl_onset: np.ndarray  # final whirl's first full turn past the angle's extreme (NaN: none)
    contact_fraction: np.ndarray  # share of the final window in contact (full rate)
    race_speed_max: np.ndarray  # max |inner-race speed| (0 for fixed races)
    motion: tuple[str, ...]  # motion class per bearing (analyses/transient/verdict.py)
    verdict: str  # "pass" | "fail" | "inconclusive"
    verdict_reasons: tuple[str, ...]
    amb_axes: tuple[str, ...]  # force-current AMB axes, e.g. "AMB 1 x"
    amb_capacity: np.ndarray  # F_c i_limit^2 / g^2 per axis [N]
    amb_bias_p: np.ndarray  # per-side bias currents carrying the static load [A]
    amb_bias_n: np.ndarray
    amb_ks: np.ndarray  # linearized negative stiffness at the operating point [N/m]
    amb_ki: np.ndarray  # linearized current gain [N/A]
    amb_peak_force: np.ndarray  # max |F| per axis over the stored history [N]
    steps: int
    newton_iterations: int
    newton_max_iterations: int
    halvings: int
    factorizations: int
    rk4_substeps: int
    wall_time: float
    # --- drop assessment (issue 12): full-rate statistics, severity, thermal load, dt check
    static_load: np.ndarray  # N per bearing, rotor resting on the aux bearings (NaN: none)
    peak_over_static: np.ndarray
    episodes: np.ndarray  # contact episodes (chatter within the hysteresis is one)
    episode_peak_mean: np.ndarray  # N
    episodes_over: np.ndarray  # (n_aux, 3) episodes peaking above 2x, 5x, 10x static
    impulse: np.ndarray  # integral of the normal force [N s]
    contact_time: np.ndarray  # s
    settle_time: np.ndarray  # s after the drop (NaN: not settled or no contact)
    dval: np.ndarray  # mean r / c after the first contact
    vval: np.ndarray  # mean |journal velocity| / (c Omega) after the first contact
    window: np.ndarray  # (2,) final window of the motion classes [s]
    window_episodes: np.ndarray
    window_whirl_turns: np.ndarray  # turns about the bearing centre (+ forward)
    window_force_max: np.ndarray  # N
    window_orbit_rms: np.ndarray  # rms distance of the journal from its mean position [m]
    temperature_time: np.ndarray  # (n_t,) s (empty without [assessment.thermal])
    temperature: np.ndarray  # (n_t, n_aux, 5) degC: journal, inner race, balls, outer race, housing
    temperature_max: np.ndarray  # degC, max over nodes and time (NaN without a network)
    heat_stored: np.ndarray  # J in the network at the end
    heat_lost: np.ndarray  # J to ambient
    clearance_closure: np.ndarray  # m, thermal closure of the clearance at the end
    dt_warnings: tuple[str, ...]
    verdict_checked: tuple[str, ...]
    # energy audit (kernels/energy.py): names and values of the work terms, E(0), E(t),
    # the residual E(t) - E(0) - sum W [J] and the residual relative to the energy moved
    energy_terms: tuple[str, ...] = ()
    energy: np.ndarray = field(default_factory=lambda: np.zeros(0))
    energy_residual: float = 0.0  # relative residual of the balance (self-check)
    # coast-down speed balance (kernels/forcing.speed_balance), full rate: integrals of the
    # friction torque and of the bearing drag + windage torque over the run [N m s]
    friction_impulse: float = 0.0
    drag_impulse: float = 0.0
    # spin-down envelope (stop_speed runs, analyses/transient/end_window.py): per block of
    # ~w/4 of the final window, full rate: end time, speed; per bearing peak force, mean
    # normal force, share in contact, whirl ratio (whirl angle / spin angle over the block)
    envelope_time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    envelope_speed: np.ndarray = field(default_factory=lambda: np.zeros(0))
    envelope_force_max: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    envelope_normal_mean: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    envelope_contact: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    envelope_whirl_ratio: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    envelope_whirl_turns: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    # step size (deck ``adaptive``; a fixed-step run: one ratio 1 over the whole run):
    # simulated time spent at each step dt x step_ratio, and the number of step changes
    step_ratio: np.ndarray = field(default_factory=lambda: np.ones(1, dtype=int))
    step_ratio_time: np.ndarray = field(default_factory=lambda: np.zeros(1))
    dt_changes: int = 0
    # event rows of a thinned history (analyses/transient/event_rows.py): full-rate
    # segments in /transient/history/event_windows (start, events, end) and the events
    # whose window did not fit in output_stride_after.event_budget (thinned)
    event_windows: int = 0
    events_not_kept: int = 0
    # Craig-Bampton reduced model (deck ``reduction``; zeros: the full model): its size,
    # the full model's frequencies on the aux bearings below cutoff / 3 and the largest
    # relative error of the reduced model's on them (analyses/transient/reduced.py)
    reduced_dofs: int = 0
    reduction_boundary: int = 0
    reduction_modes: int = 0
    reduction_cutoff: float = 0.0
    reduction_check_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reduction_error: float = 0.0
    reduction_warnings: tuple[str, ...] = ()
    UNITS = {
        "dt": "s",
        "t_reached": "s",
        "aux_stations": "1",
        "clearance": "m",
        "peak_force": "N",
        "peak_time": "s",
        "max_radius": "m",
        "max_penetration": "m",
        "first_contact": "s",
        "impacts": "1",
        "friction_energy": "J",
        "whirl_direction": "1",
        "whirl_ratio": "1",
        "final_radius": "m",
        "final_speed": "rad/s",
        "whirl_onset": "s",
        "contact_fraction": "1",
        "race_speed_max": "rad/s",
        "amb_capacity": "N",
        "amb_bias_p": "A",
        "amb_bias_n": "A",
        "amb_ks": "N/m",
        "amb_ki": "N/A",
        "amb_peak_force": "N",
        "steps": "1",
        "newton_iterations": "1",
        "newton_max_iterations": "1",
        "halvings": "1",
        "factorizations": "1",
        "rk4_substeps": "1",
        "wall_time": "s",
        "static_load": "N",
        "peak_over_static": "1",
        "episodes": "1",
        "episode_peak_mean": "N",
        "episodes_over": "1",
        "impulse": "N*s",
        "contact_time": "s",
        "settle_time": "s",
        "dval": "1",
        "vval": "1",
        "window": "s",
        "window_episodes": "1",
        "window_whirl_turns": "1",
        "window_force_max": "N",
        "window_orbit_rms": "m",
        "temperature_time": "s",
        "temperature": "degC",
        "temperature_max": "degC",
        "heat_stored": "J",
        "heat_lost": "J",
        "clearance_closure": "m",
        "energy": "J",
        "energy_residual": "1",
        "friction_impulse": "N*m*s",
        "drag_impulse": "N*m*s",
        "envelope_time": "s",
        "envelope_speed": "rad/s",
        "envelope_force_max": "N",
        "envelope_normal_mean": "N",
        "envelope_contact": "1",
        "envelope_whirl_ratio": "1",
        "envelope_whirl_turns": "1",
        "step_ratio": "1",
        "step_ratio_time": "s",
        "dt_changes": "1",
        "event_windows": "1",
        "events_not_kept": "1",
        "reduced_dofs": "1",
        "reduction_boundary": "1",
        "reduction_modes": "1",
        "reduction_cutoff": "Hz",
        "reduction_check_hz": "Hz",
        "reduction_error": "1",
    }
    DIMS = {
        **{
            k: ("aux_bearing",)
            for k in (
                "aux_names",
                "aux_stations",
                "clearance",
                "peak_force",
                "peak_time",
                "max_radius",
                "max_penetration",
                "first_contact",
                "impacts",
                "friction_energy",
                "whirl_direction",
                "whirl_ratio",
                "final_radius",
                "whirl_onset",
                "contact_fraction",
                "race_speed_max",
                "motion",
            )
        },
        "verdict_reasons": ("reason",),
        # drop assessment (analyses/transient/assess.py)
        **{
            k: ("aux_bearing",)
            for k in (
                "static_load",
                "peak_over_static",
                "episodes",
                "episode_peak_mean",
                "impulse",
                "contact_time",
                "settle_time",
                "dval",
                "vval",
                "window_episodes",
                "window_whirl_turns",
                "window_force_max",
                "window_orbit_rms",
                "temperature_max",
                "heat_stored",
                "heat_lost",
                "clearance_closure",
            )
        },
        "episodes_over": ("aux_bearing", "over_static"),  # above 2x, 5x, 10x static
        "window": ("window_edge",),  # start, end
        "temperature_time": ("temperature_time",),
        # journal, inner race, balls, outer race, housing
        "temperature": ("temperature_time", "aux_bearing", "thermal_node"),
        "dt_warnings": ("dt_warning",),
        "reduction_check_hz": ("reduction_mode",),
        "reduction_warnings": ("reduction_warning",),
        "verdict_checked": ("criterion",),
        # energy audit
        "energy_terms": ("energy_term",),
        "envelope_time": ("envelope_time",),
        "envelope_speed": ("envelope_time",),
        **{
            k: ("envelope_time", "aux_bearing")
            for k in (
                "envelope_force_max",
                "envelope_normal_mean",
                "envelope_contact",
                "envelope_whirl_ratio",
                "envelope_whirl_turns",
            )
        },
        "energy": ("energy_term",),
        "step_ratio": ("step_ratio",),
        "step_ratio_time": ("step_ratio",),
        **{
            k: ("amb_axis",)
            for k in (
                "amb_axes",
                "amb_capacity",
                "amb_bias_p",
                "amb_bias_n",
                "amb_ks",
                "amb_ki",
                "amb_peak_force",
            )
        },
    }
    COORDS = {"aux_bearing": "aux_names", "amb_axis": "amb_axes", "energy_term": "energy_terms"}
