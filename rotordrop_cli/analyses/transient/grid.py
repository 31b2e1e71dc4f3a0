"""The step and output grid of the drop transient (t = t_base + k dt): which output stride a
chunk uses (deck ``output_stride_after``: long runs thin their rows) and which step ratio
an adaptive step may take from a grid index (deck ``adaptive``)."""

from __future__ import annotations

from rotordrop_cli.deck.transient import TransientAnalysis


def stride_schedule(opt: TransientAnalysis, stride: int, k: int, n: int) -> tuple[int, int]:
    """(stride, steps) of the chunk from grid index k: ``output_stride_after`` from its
    time on; a chunk never crosses the switch. Sub-steps (stride 0) are unchanged. With
    event rows (``event_window`` > 0) the kernel keeps ``stride``: the driver's flush
    thins (analyses/transient/event_rows.py)."""
    thin = opt.output_stride_after
    if thin is None or stride == 0:
        return stride, n
    if thin.event_window > 0:  # event rows: the kernel keeps its stride, flush() thins
        return stride, n
    k_switch = int(round(thin.time / opt.dt))
    if k >= k_switch:
        return thin.stride, n
    return stride, min(n, k_switch - k)


def ratio_fit(m: int, k: int, n: int, stride: int) -> int:
    """The largest step ratio <= m usable from grid index k for n grid steps: a power of two
    that divides k (steps stay on the grid), is at most n (a chunk or phase never overruns)
    and divides the output stride or is a multiple of it (rows stay on the stride grid)."""
    while m > 1 and (k % m or m > n or (stride % m and m % max(stride, 1))):
        m //= 2
    return max(m, 1)
