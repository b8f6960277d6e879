"""The evaluation's figures, as PNG bytes, each drawn the one way of ``aarb_env.plotting``: the protocol's performance
profiles and learning curves (``agents.protocol.statistics``) and a cell's time series of every policy
(``agents.protocol.report``)."""

from __future__ import annotations

import math

import numpy as np

from aarb_env.plotting import grid, new_figure, png_bytes
from agents.protocol.scores import FLOOR, PASSIVE, REFERENCES

# ---------------------------------------------------------------------------------------------------- protocol


REFERENCE_STYLE = {PASSIVE: dict(color="0.45", linestyle="--"), FLOOR: dict(color="k", linestyle=":")}


def profile_figure(profiles: dict, score_label: str = "normalised score τ (0 passive, 1 clairvoyant)") -> bytes:
    """PNG: per driver mode, the fraction of runs with score > tau vs tau, one line (and band) per policy."""
    taus = np.asarray(profiles["taus"], dtype=float)
    drivers = list(profiles["drivers"])
    policies = list(dict.fromkeys(p for d in drivers for p in profiles["drivers"][d]))
    colours = {p: f"C{i % 10}" for i, p in enumerate(p for p in policies if p not in REFERENCES)}
    figure, axes = grid(len(drivers))
    for ax, driver in zip(axes, drivers):
        for policy in policies:
            curve = profiles["drivers"][driver].get(policy)
            if curve is None:
                continue
            style = REFERENCE_STYLE.get(policy, dict(color=colours.get(policy), linestyle="-"))
            ax.plot(taus, curve["fraction"], label=policy, linewidth=1.4, **style)
            ax.fill_between(taus, curve["low"], curve["high"], color=style["color"], alpha=0.2, linewidth=0)
        ax.set_xlim(taus.min(), taus.max())
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"driver {driver}", fontsize=10)
        ax.set_xlabel(score_label)
        ax.set_ylabel("fraction of runs with score > τ")
        ax.grid(alpha=0.3)
    if not drivers:
        axes[0].text(0.5, 0.5, "no task", ha="center", va="center", transform=axes[0].transAxes)
    handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        figure.legend(handles, labels, loc="upper center", ncol=min(6, len(labels)), fontsize=8, frameon=False)
    figure.tight_layout(rect=(0, 0, 1, 0.9 if labels else 1))
    return png_bytes(figure)


def _grid(titles: list, width: float, height: float, rows_per_title: int = 1):
    """(figure, axes, cols): up to three panels a row, each ``rows_per_title`` axes high, every axis hidden until
    drawn on."""
    cols = max(1, min(3, len(titles)))
    rows = max(1, math.ceil(len(titles) / cols))
    figure = new_figure(width * cols, height * rows + 0.6)
    axes = figure.subplots(rows_per_title * rows, cols, squeeze=False)
    for ax in axes.ravel():
        ax.set_visible(False)
    return figure, axes, cols


def _label_colours(panels: dict) -> dict:
    """One colour per label in every panel."""
    labels = list(dict.fromkeys(label for title in panels for label in panels[title]))
    return {label: f"C{i % 10}" for i, label in enumerate(labels)}


def _iqm_axis(ax, title, ylabel: str) -> None:
    """A validation-IQM axis: symlog (linear on [-1, 1]), the floor at 1 and the passive car at 0."""
    ax.set_title(str(title), fontsize=10)
    ax.set_yscale("symlog", linthresh=1.0)
    ax.axhline(1.0, color="k", linestyle=":", linewidth=1.0)
    ax.axhline(0.0, color="0.45", linestyle="--", linewidth=1.0)
    ax.set_ylabel(ylabel)


def _finish(figure, axes, titles) -> bytes:
    if not titles:
        axes[0, 0].set_visible(True)
        axes[0, 0].text(0.5, 0.5, "no curve", ha="center", va="center", transform=axes[0, 0].transAxes)
    figure.tight_layout()
    return png_bytes(figure)


def learning_figure(curves: dict) -> bytes:
    """PNG: per panel title, the validation IQM vs env steps of each label with its interval band (top: linear on
    [-1, 1], passive to floor, and logarithmic beyond, a policy far worse than the passive car), and below it the
    gap to the floor that is left, 1 - IQM = (J - J_floor) / (J_passive - J_floor) on a log axis: where the
    policies are all near the floor (IQM 0.99 and up) the top panel cannot tell them apart, this one can."""
    titles = list(curves)
    figure, panels, cols = _grid(titles, 5.5, 8.0, rows_per_title=2)
    colors = _label_colours(curves)
    for n, title in enumerate(titles):
        ax, gap = panels[2 * (n // cols), n % cols], panels[2 * (n // cols) + 1, n % cols]
        ax.set_visible(True)
        gap.set_visible(True)
        for label, c in curves[title].items():
            steps, color = np.asarray(c["steps"]), colors[label]
            ax.plot(steps, c["iqm"], label=label, color=color, linewidth=1.4)
            ax.fill_between(steps, c["low"], c["high"], color=color, alpha=0.2, linewidth=0)
            left = lambda v: np.clip(1.0 - np.asarray(v, dtype=float), 1e-5, None)
            gap.plot(steps, left(c["iqm"]), label=label, color=color, linewidth=1.4)
            gap.fill_between(steps, left(c["high"]), left(c["low"]), color=color, alpha=0.2, linewidth=0)
        _iqm_axis(ax, title, "validation IQM (0 passive, 1 clairvoyant; symlog)")
        gap.set_yscale("log")
        gap.axhline(1.0, color="0.45", linestyle="--", linewidth=1.0)
        gap.set_ylabel("gap to the floor left: 1 - IQM (log)")
        for a in (ax, gap):
            a.set_xlabel("env steps")
            a.grid(alpha=0.3)
        if curves[title]:
            ax.legend(fontsize=8, frameon=False)
    return _finish(figure, panels, titles)


def seed_curves_figure(histories: dict) -> bytes:
    """PNG: per panel, every training seed's validation IQM against env steps (one thin line per seed, one colour
    per label; symlog: linear on [-1, 1]), so that a seed that falls after its best is seen, not averaged away."""
    titles = list(histories)
    figure, axes, cols = _grid(titles, 5.5, 4.2)
    colors = _label_colours(histories)
    for n, title in enumerate(titles):
        ax = axes[n // cols, n % cols]
        ax.set_visible(True)
        for label, seeds in histories[title].items():
            for k, history in enumerate(seeds):
                steps = [e["step"] for e in history]
                iqm = [math.nan if e["iqm"] is None else e["iqm"] for e in history]
                ax.plot(steps, iqm, color=colors[label], linewidth=0.9, alpha=0.8, label=label if k == 0 else None)
        _iqm_axis(ax, title, "validation IQM per seed (symlog)")
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
        if histories[title]:
            ax.legend(fontsize=8, frameon=False)
    return _finish(figure, axes, titles)


# ---------------------------------------------------------------------------------------------------- cells


PANELS = (("roll", np.degrees, "roll [deg]"), ("yaw_rate", np.degrees, "yaw rate [deg/s]"),
          ("lateral_deviation", None, "lat. deviation [m]"), ("lateral_acceleration", None, "lat. acc. [m/s²]"),
          ("steering_wheel_angle", np.degrees, "SW angle [deg]"), ("steering_wheel_torque", None, "SW torque [N m]"),
          ("roll_torque", None, "roll torque [N m]"))
"""Figure panels: signal, conversion from SI, axis label (SW: steering wheel)."""


def cell_figure(cell: str, by_policy: dict) -> bytes:
    """PNG: the first seed's time series of every policy, overlaid, one panel per signal."""
    figure = new_figure(8.5, 11)
    axes = figure.subplots(len(PANELS), 1, sharex=True)
    styles = ["-", "--", "-.", ":"]
    for i, (policy, s) in enumerate(by_policy.items()):
        style = dict(linestyle=styles[(i // 10) % len(styles)], linewidth=1.6 if policy == FLOOR else 1.1)
        for ax, (name, convert, _) in zip(axes, PANELS):
            values = s[name] if convert is None else convert(s[name])
            ax.plot(s["time"], values, label=policy, color=f"C{i % 10}", **style)
    for ax, (_, _, label) in zip(axes, PANELS):
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.975), ncol=min(5, max(1, len(labels))),
                  fontsize=8, frameon=False)
    figure.suptitle(cell, fontsize=10, y=0.995)
    axes[-1].set_xlabel("time [s]")
    figure.tight_layout(rect=(0, 0, 1, 0.94))
    return png_bytes(figure, dpi=90)
