"""Figures of the ``sbwopt pareto`` report.

Four figures, each built on a :class:`matplotlib.figure.Figure` with the Agg
canvas (no pyplot, no global backend switch) and turned into PNG bytes by
:func:`png_bytes`:

- :func:`pareto_pairs_figure`: every pair of objectives as a scatter plot
  (a strip plot for a single objective), the front highlighted and the
  thesis's seven designs marked;
- :func:`torque_time_figure`: required, rendered and part torques against time
  for the chosen design;
- :func:`torque_rate_figure`: required torque against steering rate with the
  four power quadrants (thesis Figure 32);
- :func:`energy_bars_figure`: brake and motor energy per design on a log scale
  (thesis Figures 47–49).
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import matplotlib as mpl
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

__all__ = [
    "UNIT_SUFFIXES",
    "AxisScale",
    "ThesisPoint",
    "ProblemPick",
    "metric_unit",
    "metric_label",
    "axis_scale",
    "configuration_kind",
    "select_problems",
    "pareto_pairs_figure",
    "torque_time_figure",
    "torque_rate_figure",
    "energy_bars_figure",
    "png_bytes",
    "figure_width_in",
]

#: metric-name suffix -> unit, longest suffixes first (``_nm2`` before ``_nm``)
UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_nm_per_rad", "N·m/rad"),
    ("_nm2", "N·m²"),
    ("_usd", "USD"),
    ("_pct", "%"),
    ("_kg", "kg"),
    ("_nm", "N·m"),
    ("_j", "J"),
    ("_w", "W"),
    ("_a", "A"),
)

#: short readable names of the usual objectives
_PRETTY = {"pi_nm2": "PI", "energy_j": "energy", "cost_usd": "cost", "mass_kg": "mass"}

#: metrics that may be drawn on a log axis (energies, powers, the PI)
_LOG_SUFFIXES = ("_j", "_w", "_nm2")

#: the seven part configurations, indexed by spring + 2·brake + 4·motor
_KINDS = np.array(["", "S", "B", "S+B", "M", "S+M", "B+M", "S+B+M"], dtype=object)
_KIND_ORDER = ("S", "B", "M", "S+B", "S+M", "B+M", "S+B+M")

#: colours (matplotlib's default cycle, named for what they show)
C_REQ, C_SBW = "#111111", "#d62728"
C_SPRING, C_BRAKE, C_MOTOR = "#2ca02c", "#ff7f0e", "#1f77b4"
C_FRONT, C_FEASIBLE, C_INFEASIBLE = "#1f77b4", "#c4c4c4", "#e7969c"
C_THESIS_FRONT = "#ffbf00"

_RC: dict[RcKeyType, Any] = {
    "font.size": 9.5,
    "axes.titlesize": 10,
    "axes.labelsize": 9.5,
    "xtick.labelsize": 8.5,
    "ytick.labelsize": 8.5,
    "legend.fontsize": 8.5,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "savefig.facecolor": "white",
    "figure.facecolor": "white",
}

#: width of every report figure, inches (the HTML shows them at 96 px per inch)
_WIDTH_IN = 9.6


# ---------------------------------------------------------------------- names and scales
def metric_unit(name: str) -> str:
    """The unit a metric name's suffix gives (``"energy_j"`` → ``"J"``; ``""`` if none)."""
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return ""


def metric_label(name: str) -> str:
    """A readable axis label with the unit, e.g. ``"pi_nm2"`` → ``"PI (N·m²)"``."""
    unit = metric_unit(name)
    if name in _PRETTY:
        base = _PRETTY[name]
    else:
        base = name
        for suffix, _ in UNIT_SUFFIXES:
            if name.endswith(suffix):
                base = name[: -len(suffix)]
                break
        base = base.replace("_", " ")
    return f"{base} ({unit})" if unit else base


@dataclass(frozen=True)
class AxisScale:
    """How one metric is drawn: linear, or log with values below ``clip_at`` raised to it.

    Attributes
    ----------
    name : str
        Metric name.
    log : bool
        Log axis.
    clip_at : float or None
        On a log axis, values below this (zeros, exact designs' PI of ~1e-33)
        are drawn at this value; None where nothing needs clipping.
    """

    name: str
    log: bool = False
    clip_at: float | None = None

    def display(self, values: np.ndarray) -> np.ndarray:
        """The values as drawn (clipped from below on a log axis)."""
        v = np.asarray(values, dtype=float)
        if self.log and self.clip_at is not None:
            return np.maximum(v, self.clip_at)
        return v

    def clipped(self, values: np.ndarray) -> np.ndarray:
        """Mask of the values drawn at ``clip_at`` rather than where they are."""
        v = np.asarray(values, dtype=float)
        if self.log and self.clip_at is not None:
            return v < self.clip_at
        return np.zeros(v.shape, dtype=bool)

    @property
    def label(self) -> str:
        """Axis label with unit, ``log`` and the clipping note."""
        text = metric_label(self.name)
        if self.log:
            text += ", log"
            if self.clip_at is not None:
                text += f"\n(< {_short(self.clip_at)} drawn at {_short(self.clip_at)})"
        return text


def _short(v: float) -> str:
    """A compact number: ``1e-06``, ``0.001``, ``2.5``."""
    return f"{v:.0e}" if (v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5)) else f"{v:.3g}"


def axis_scale(name: str, values: np.ndarray, *, decades: float = 2.0) -> AxisScale:
    """Choose a linear or log axis for a metric from the values to be drawn.

    Energies, powers and the PI (names ending ``_j``, ``_w``, ``_nm2``) go on
    a log axis when their meaningful positive values span more than ``decades``
    decades.  Values below 1e-9 of the largest count as numerically zero (an
    exact design's PI is ~1e-33); on a log axis everything below the display
    floor (a decade under the smallest meaningful value, but no lower than six
    decades under the largest) is drawn at the floor.

    Parameters
    ----------
    name : str
        Metric name.
    values : ndarray
        The values to be drawn (non-finite ones are ignored).
    decades : float
        Span above which a log axis is used.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not name.endswith(_LOG_SUFFIXES) or v.size == 0 or np.any(v < 0):
        return AxisScale(name)
    vmax = float(v.max())
    if vmax <= 0:
        return AxisScale(name)
    meaningful = v[v > vmax * 1e-9]
    vmin = float(meaningful.min())
    if vmax / vmin <= 10.0**decades:
        return AxisScale(name)
    floor = max(
        10.0 ** (math.floor(math.log10(vmin)) - 1), 10.0 ** (math.floor(math.log10(vmax)) - 6)
    )
    clip = floor if np.any(v < floor) else None
    return AxisScale(name, log=True, clip_at=clip)


def configuration_kind(spring_id, brake_id, motor_id) -> np.ndarray:
    """Which parts each design has: ``"S"``, ``"B+M"``, ... (``""`` for none).

    Parameters
    ----------
    spring_id, brake_id, motor_id : array-like of str
        Part ids, empty (or missing) where the part is absent.
    """

    def present(ids) -> np.ndarray:
        s = pd.Series(ids, dtype=object).fillna("").astype(str).str.strip()
        return (s != "").to_numpy()

    code = present(spring_id) * 1 + present(brake_id) * 2 + present(motor_id) * 4
    return _KINDS[code]


def figure_width_in(fig: Figure) -> float:
    """The figure width, inches."""
    return float(fig.get_figwidth())


def png_bytes(fig: Figure, dpi: int = 150) -> bytes:
    """Render a figure to PNG bytes (Agg), with no timestamp or software metadata."""
    buf = io.BytesIO()
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def _new_figure(
    width_in: float,
    height_in: float,
    layout: Literal["constrained", "compressed", "tight"] | None = "constrained",
) -> Figure:
    """A figure on an Agg canvas; ``layout=None`` for the fixed margins of :func:`_margins`."""
    fig = Figure(figsize=(width_in, height_in), layout=layout)
    FigureCanvasAgg(fig)
    return fig


# ----------------------------------------------------------------------- Pareto pairs
@dataclass(frozen=True)
class ThesisPoint:
    """A thesis design to mark on the Pareto pairs.

    Attributes
    ----------
    short : str
        ``"S"``, ``"B+M"``, ...
    label : str
        The thesis's name (``"Fully Passive (Spring)"``).
    design_id : str
        Its design id in this study.
    status : str
        ``"front"``, ``"dominated"`` or ``"infeasible"``.
    values : dict
        Its objective values, ``{metric: float}``.
    """

    short: str
    label: str
    design_id: str
    status: str
    values: dict[str, float]


_THESIS_STYLE = {
    "front": {
        "marker": "D",
        "s": 46,
        "facecolor": C_THESIS_FRONT,
        "edgecolor": "#000000",
        "linewidths": 0.9,
        "label": "thesis design, on the front",
    },
    "dominated": {
        "marker": "D",
        "s": 42,
        "facecolor": "#ffffff",
        "edgecolor": "#000000",
        "linewidths": 1.1,
        "label": "thesis design, dominated",
    },
    "infeasible": {
        "marker": "D",
        "s": 42,
        "facecolor": "#ffffff",
        "edgecolor": C_SBW,
        "linewidths": 1.3,
        "label": "thesis design, infeasible",
    },
}


def _bool_column(df: pd.DataFrame, name: str) -> np.ndarray:
    if name not in df.columns:
        return np.zeros(len(df), dtype=bool)
    col = df[name]
    if col.dtype == bool:
        return col.to_numpy()
    text = col.astype(str).str.strip().str.lower()
    return text.isin(("true", "1", "yes", "1.0")).to_numpy()


@dataclass(frozen=True)
class _Layers:
    """Index sets of the designs drawn in each layer of the Pareto pairs."""

    infeasible: np.ndarray
    feasible: np.ndarray
    front: np.ndarray
    n_infeasible: int
    n_feasible: int


def _layers(
    designs: pd.DataFrame,
    objectives: Sequence[str],
    max_background: int,
    max_infeasible: int,
    seed: int = 0,
) -> _Layers:
    vals = designs[list(objectives)].to_numpy(dtype=float)
    finite = np.all(np.isfinite(vals), axis=1)
    feasible = _bool_column(designs, "feasible") & finite
    front = _bool_column(designs, "pareto") & feasible
    background = np.flatnonzero(feasible & ~front)
    infeasible = np.flatnonzero(~feasible & finite)
    rng = np.random.default_rng(seed)
    n_bg, n_inf = background.size, infeasible.size
    if n_bg > max_background:
        background = np.sort(rng.choice(background, max_background, replace=False))
    if n_inf > max_infeasible:
        infeasible = np.array([], dtype=int)
    return _Layers(
        infeasible=infeasible,
        feasible=background,
        front=np.flatnonzero(front),
        n_infeasible=n_inf,
        n_feasible=n_bg,
    )


def pareto_pairs_figure(
    designs: pd.DataFrame,
    objectives: Sequence[str],
    thesis: Sequence[ThesisPoint] = (),
    chosen_id: str | None = None,
    *,
    max_background: int = 20000,
    max_infeasible: int = 5000,
) -> Figure:
    """Scatter plots of every pair of objectives (a strip plot for one objective).

    Feasible designs are light grey, infeasible ones faint red crosses (left
    out when there are more than ``max_infeasible``), the exact front blue,
    the chosen design ringed, and the thesis designs diamonds labelled with
    their short names (filled gold on the front, hollow black when dominated,
    hollow red when infeasible).  Energy and PI axes turn logarithmic when they
    span more than two decades; the axis label then says where values too
    small to show (an exact design's PI) are drawn.

    Parameters
    ----------
    designs : DataFrame
        One row per design with ``design_id``, ``feasible``, ``pareto`` and the
        objective columns (plus the part ids for the one-objective strip plot).
    objectives : sequence of str
        Objective names (1–6), all minimised.
    thesis : sequence of ThesisPoint
        Thesis designs in the study's space.
    chosen_id : str, optional
        The design plotted in the torque figures.
    max_background : int
        At most this many feasible off-front designs are drawn (a seeded random
        subset beyond; the legend gives both counts).
    max_infeasible : int
        Infeasible designs are drawn only up to this count.

    Returns
    -------
    Figure
    """
    objectives = list(objectives)
    if not objectives:
        raise ValueError("pareto_pairs_figure needs at least one objective")
    missing = [o for o in objectives if o not in designs.columns]
    if missing:
        raise ValueError(f"designs has no column for objective(s) {', '.join(missing)}")
    layers = _layers(designs, objectives, max_background, max_infeasible)
    with mpl.rc_context(_RC):
        if len(objectives) == 1:
            return _strip_figure(designs, objectives[0], layers, thesis, chosen_id)
        return _corner_figure(designs, objectives, layers, thesis, chosen_id)


def _scales(
    designs: pd.DataFrame,
    objectives: Sequence[str],
    layers: _Layers,
    thesis: Sequence[ThesisPoint],
) -> dict[str, AxisScale]:
    shown = np.concatenate([layers.feasible, layers.front])
    if shown.size == 0:
        shown = layers.infeasible
    out = {}
    for name in objectives:
        v = designs[name].to_numpy(dtype=float)[shown]
        extra = np.array([t.values.get(name, np.nan) for t in thesis], dtype=float)
        out[name] = axis_scale(name, np.concatenate([v, extra]))
    return out


def _legend_handles(layers: _Layers, thesis: Sequence[ThesisPoint], chosen: bool) -> list:
    h = []
    if layers.n_infeasible:
        note = "" if layers.infeasible.size else ", not drawn"
        h.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="x",
                ms=4,
                color=C_INFEASIBLE,
                label=f"infeasible ({layers.n_infeasible}{note})",
            )
        )
    if layers.n_feasible:
        drawn = (
            "" if layers.feasible.size == layers.n_feasible else f"; {layers.feasible.size} drawn"
        )
        h.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="o",
                ms=4,
                color=C_FEASIBLE,
                label=f"feasible, dominated ({layers.n_feasible}{drawn})",
            )
        )
    h.append(
        Line2D(
            [],
            [],
            ls="none",
            marker="o",
            ms=5,
            mfc=C_FRONT,
            mec="#08306b",
            mew=0.5,
            label=f"Pareto front ({layers.front.size})",
        )
    )
    if chosen:
        h.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="o",
                ms=10,
                mfc="none",
                mec="#000000",
                mew=1.2,
                label="chosen design (torque plots)",
            )
        )
    for status in ("front", "dominated", "infeasible"):
        if any(t.status == status for t in thesis):
            st = _THESIS_STYLE[status]
            h.append(
                Line2D(
                    [],
                    [],
                    ls="none",
                    marker="D",
                    ms=6,
                    mfc=st["facecolor"],
                    mec=st["edgecolor"],
                    mew=st["linewidths"],
                    label=st["label"],
                )
            )
    return h


def _draw_layers(
    ax, x: np.ndarray, y: np.ndarray, layers: _Layers, chosen_mask: np.ndarray, front_size: float
) -> None:
    if layers.infeasible.size:
        ax.scatter(
            x[layers.infeasible],
            y[layers.infeasible],
            s=7,
            marker="x",
            c=C_INFEASIBLE,
            linewidths=0.6,
            alpha=0.6,
            zorder=1,
            rasterized=True,
        )
    if layers.feasible.size:
        ax.scatter(
            x[layers.feasible],
            y[layers.feasible],
            s=9,
            c=C_FEASIBLE,
            edgecolors="none",
            zorder=2,
            rasterized=True,
        )
    if layers.front.size:
        ax.scatter(
            x[layers.front],
            y[layers.front],
            s=front_size,
            c=C_FRONT,
            edgecolors="#08306b",
            linewidths=0.4,
            zorder=3,
        )
    if chosen_mask.any():
        ax.scatter(
            x[chosen_mask],
            y[chosen_mask],
            s=110,
            facecolors="none",
            edgecolors="#000000",
            linewidths=1.2,
            zorder=4,
        )


def _draw_thesis(
    ax,
    thesis: Sequence[ThesisPoint],
    xname: str,
    yname: str | None,
    xscale: AxisScale,
    yscale: AxisScale | None,
    ykind: dict | None = None,
):
    """Draw the thesis markers; returns (points in data coords, labels) for labelling."""
    pts, labels = [], []
    for status in ("front", "dominated", "infeasible"):
        sel = [t for t in thesis if t.status == status]
        if not sel:
            continue
        xs = xscale.display(np.array([t.values.get(xname, np.nan) for t in sel]))
        if ykind is not None:
            ys = np.array([ykind.get(t.short, np.nan) for t in sel], dtype=float)
        else:
            assert yscale is not None and yname is not None, "a y axis needs a name and a scale"
            ys = yscale.display(np.array([t.values.get(yname, np.nan) for t in sel]))
        ok = np.isfinite(xs) & np.isfinite(ys)
        style = {k: v for k, v in _THESIS_STYLE[status].items() if k != "label"}
        ax.scatter(xs[ok], ys[ok], zorder=5, **style)
        for t, xv, yv, good in zip(sel, xs, ys, ok, strict=True):
            if good:
                pts.append((xv, yv))
                labels.append(t.short)
    return pts, labels


def _place_labels(fig: Figure, ax, pts, labels) -> None:
    """Label points with short texts, choosing offsets that avoid overlaps.

    Greedy, top to bottom: for each label try a ring of offsets and keep the
    first whose box (measured by the renderer) stays inside the axes and
    clears the labels already placed and the labelled points; failing that,
    the one of least overlap.  Labels set far from their point get a leader
    line.  Needs fixed axes positions (no layout engine).
    """
    if not pts:
        return
    ax.get_xlim(), ax.get_ylim()  # settle autoscaled limits before using transData
    canvas = fig.canvas
    if not isinstance(canvas, FigureCanvasAgg):  # every figure here is made on Agg already
        canvas = FigureCanvasAgg(fig)
    renderer = canvas.get_renderer()
    ax_box = ax.get_window_extent(renderer)
    scale = fig.dpi / 72.0
    disp = ax.transData.transform(np.asarray(pts, dtype=float))
    pad = 4.0 * scale
    placed: list[tuple[float, float, float, float]] = []
    fs = 8.0
    order = np.lexsort((disp[:, 0], -disp[:, 1]))
    for i in order:
        probe = _label(ax, labels[i], pts[i], (0, 0), fs)
        ext = probe.get_window_extent(renderer)
        w, h = ext.width, ext.height
        px, py = disp[i]
        cands = []
        for r in (4.0, 9.0, 15.0, 22.0):
            rr = r * scale
            cands += [
                (rr, rr * 0.6),
                (rr, -rr * 0.6 - h),
                (-rr - w, rr * 0.6),
                (-rr - w, -rr * 0.6 - h),
                (-w / 2, rr),
                (-w / 2, -rr - h),
                (rr + 2 * scale, -h / 2),
                (-rr - w - 2 * scale, -h / 2),
            ]
        others = np.delete(disp, i, axis=0)
        best, best_cost = cands[0], np.inf
        for dx, dy in cands:
            box = (px + dx, py + dy, px + dx + w, py + dy + h)
            outside = (
                box[0] < ax_box.x0
                or box[2] > ax_box.x1
                or box[1] < ax_box.y0
                or box[3] > ax_box.y1
            )
            cost = sum(_overlap(box, b) for b in placed)
            hit = np.count_nonzero(
                (others[:, 0] > box[0] - pad)
                & (others[:, 0] < box[2] + pad)
                & (others[:, 1] > box[1] - pad)
                & (others[:, 1] < box[3] + pad)
            )
            cost += hit * w * h * 0.3 + (w * h * 4.0 if outside else 0.0)
            cost += 1e-3 * math.hypot(dx + w / 2, dy + h / 2)  # prefer near
            if cost < best_cost:
                best, best_cost = (dx, dy), cost
            if cost < 1.0:
                break
        dx, dy = best
        placed.append((px + dx, py + dy, px + dx + w, py + dy + h))
        probe.remove()
        far = math.hypot(dx + w / 2, dy + h / 2) > 14 * scale + max(w, h) / 2
        _label(ax, labels[i], pts[i], (dx / scale, dy / scale), fs, leader=far)


def _label(ax, text: str, xy, offset_pt, fontsize: float, leader: bool = False):
    arrow = {"arrowstyle": "-", "lw": 0.5, "color": "#444444", "shrinkA": 0, "shrinkB": 3}
    return ax.annotate(
        text,
        xy=xy,
        xytext=offset_pt,
        textcoords="offset points",
        ha="left",
        va="bottom",
        fontsize=fontsize,
        fontweight="bold",
        zorder=6,
        annotation_clip=False,
        bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.75},
        arrowprops=arrow if leader else None,
    )


def _overlap(a, b) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if (w > 0 and h > 0) else 0.0


def _floor_lines(ax, xs: AxisScale, ys: AxisScale | None) -> None:
    """Dotted lines at the display floors of clipped log axes."""
    style = {"color": "#888888", "lw": 0.8, "ls": ":", "zorder": 1.5}
    if xs.log and xs.clip_at is not None:
        ax.axvline(xs.clip_at, **style)
    if ys is not None and ys.log and ys.clip_at is not None:
        ax.axhline(ys.clip_at, **style)


def _margins(
    width_in: float, height_in: float, left: float, right: float, bottom: float, top: float
) -> dict[str, float]:
    """Gridspec margins (figure fractions) from margins in inches."""
    return {
        "left": left / width_in,
        "right": 1.0 - right / width_in,
        "bottom": bottom / height_in,
        "top": 1.0 - top / height_in,
    }


#: room for the legend right of a single panel, inches
_LEGEND_IN = 2.9


def _corner_figure(designs, objectives, layers, thesis, chosen_id) -> Figure:
    """Lower-triangle grid: column j plots objective j on x, row i objective i+1 on y.

    Fixed margins (no layout engine): the labels are placed once, against
    the final axes positions, and nothing moves afterwards.
    """
    k = len(objectives) - 1
    if k == 1:
        width, height = _WIDTH_IN, 4.6
        box = _margins(width, height, 1.0, _LEGEND_IN, 0.75, 0.15)
    else:
        panel = min(2.85, 8.5 / k)
        width, height = max(_WIDTH_IN, panel * k + 1.15), panel * k + 0.9
        box = _margins(width, height, 1.0, 0.15, 0.75, 0.15)
    fig = _new_figure(width, height, layout=None)
    scales = _scales(designs, objectives, layers, thesis)
    ids = designs["design_id"].astype(str).to_numpy()
    chosen_mask = ids == chosen_id if chosen_id else np.zeros(len(ids), dtype=bool)
    front_size = 22.0 if layers.front.size <= 200 else (12.0 if layers.front.size <= 2000 else 6.0)
    gs = fig.add_gridspec(k, k, wspace=0.07, hspace=0.07, **box)
    grid: dict[tuple[int, int], Axes] = {}
    for i in range(k):
        for j in range(i + 1):
            sharex = grid.get((j, j)) if i > j else None
            sharey = grid.get((i, 0)) if j > 0 else None
            ax = fig.add_subplot(gs[i, j], sharex=sharex, sharey=sharey)
            xs, ys = scales[objectives[j]], scales[objectives[i + 1]]
            if sharex is None and xs.log:
                ax.set_xscale("log")
            if sharey is None and ys.log:
                ax.set_yscale("log")
            grid[(i, j)] = ax
    labelled = []
    for (i, j), ax in grid.items():
        xname, yname = objectives[j], objectives[i + 1]
        xs, ys = scales[xname], scales[yname]
        x = xs.display(designs[xname].to_numpy(dtype=float))
        y = ys.display(designs[yname].to_numpy(dtype=float))
        _draw_layers(ax, x, y, layers, chosen_mask, front_size)
        _floor_lines(ax, xs, ys)
        pts, labels = _draw_thesis(ax, thesis, xname, yname, xs, ys)
        labelled.append((ax, pts, labels))
        if i == k - 1:
            ax.set_xlabel(xs.label)
        else:
            ax.tick_params(labelbottom=False)
        if j == 0:
            ax.set_ylabel(ys.label)
        else:
            ax.tick_params(labelleft=False)
    handles = _legend_handles(layers, thesis, bool(chosen_mask.any()))
    if k == 1:
        fig.legend(
            handles=handles,
            loc="upper left",
            frameon=False,
            bbox_to_anchor=(box["right"] + 0.15 / width, box["top"]),
        )
    else:
        fig.legend(
            handles=handles,
            loc="upper right",
            bbox_to_anchor=(0.99, 0.99),
            frameon=False,
            fontsize=9,
        )
    for ax, pts, labels in labelled:
        _place_labels(fig, ax, pts, labels)
    return fig


def _strip_figure(designs, name, layers, thesis, chosen_id) -> Figure:
    kinds = configuration_kind(
        designs.get("spring_id", pd.Series([""] * len(designs))),
        designs.get("brake_id", pd.Series([""] * len(designs))),
        designs.get("motor_id", pd.Series([""] * len(designs))),
    )
    present = [k for k in _KIND_ORDER if np.any(kinds == k)]
    row = {k: float(r) for r, k in enumerate(present)}
    width, height = _WIDTH_IN, 0.45 * max(len(present), 2) + 1.6
    box = _margins(width, height, 1.0, _LEGEND_IN, 0.75, 0.15)
    fig = _new_figure(width, height, layout=None)
    ax = fig.add_subplot(fig.add_gridspec(1, 1, **box)[0, 0])
    scale = _scales(designs, [name], layers, thesis)[name]
    if scale.log:
        ax.set_xscale("log")
    x = scale.display(designs[name].to_numpy(dtype=float))
    # deterministic jitter within a row (golden-ratio sequence), no randomness
    jitter = (np.mod(np.arange(len(designs)) * 0.6180339887, 1.0) - 0.5) * 0.5
    y = np.array([row.get(k, np.nan) for k in kinds], dtype=float) + jitter
    ids = designs["design_id"].astype(str).to_numpy()
    chosen_mask = ids == chosen_id if chosen_id else np.zeros(len(ids), dtype=bool)
    _draw_layers(ax, x, y, layers, chosen_mask, 26.0)
    _floor_lines(ax, scale, None)
    pts, labels = _draw_thesis(ax, thesis, name, None, scale, None, ykind=row)
    ax.set_yticks(list(row.values()), list(row.keys()))
    ax.set_ylim(-0.7, len(present) - 0.3)
    ax.invert_yaxis()
    ax.set_xlabel(scale.label)
    ax.set_ylabel("parts (S spring, B brake, M motor)")
    ax.grid(axis="y", visible=False)
    fig.legend(
        handles=_legend_handles(layers, thesis, bool(chosen_mask.any())),
        loc="upper left",
        frameon=False,
        bbox_to_anchor=(box["right"] + 0.15 / width, box["top"]),
    )
    _place_labels(fig, ax, pts, labels)
    return fig


# ---------------------------------------------------------------------- torque figures
@dataclass(frozen=True)
class ProblemPick:
    """A problem of the chosen design picked for the torque figures, and why."""

    index: int
    reason: str


def select_problems(results: Sequence, most: int = 2) -> list[ProblemPick]:
    """Pick the problems to plot: the first, and the one of largest peak demand.

    Parameters
    ----------
    results : sequence of AllocationResult
        The chosen design's allocations, one per problem.
    most : int
        At most this many picks (1 or 2).
    """
    if not results:
        return []
    picks = [ProblemPick(0, "first problem")]
    peaks = np.array([float(np.max(np.abs(r.trace.torque_nm))) for r in results])
    j = int(np.argmax(peaks))
    if most > 1 and j != 0 and peaks[j] > peaks[0]:
        picks.append(ProblemPick(j, f"largest peak demand, {peaks[j]:.2f} N·m"))
    return picks


def _present(result) -> dict[str, bool]:
    d = result.design
    return {
        "spring": d.spring is not None,
        "brake": d.brake is not None,
        "motor": d.motor is not None,
    }


def torque_time_figure(results: Sequence, picks: Sequence[ProblemPick]) -> Figure:
    """Required, rendered and part torques against time, one panel per picked problem.

    Parameters
    ----------
    results : sequence of AllocationResult
        The chosen design's allocations.
    picks : sequence of ProblemPick
        Which of them to draw (see :func:`select_problems`).
    """
    with mpl.rc_context(_RC):
        n = len(picks)
        fig = _new_figure(_WIDTH_IN, 2.55 * n + 0.7)
        axes = fig.subplots(n, 1, squeeze=False)[:, 0]
        for ax, pick in zip(axes, picks, strict=True):
            r = results[pick.index]
            t = np.asarray(r.trace.time_s)
            has = _present(r)
            ax.plot(t, r.trace.torque_nm, color=C_REQ, lw=1.7, label="τ_req (required)")
            if has["spring"]:
                ax.plot(t, r.spring_torque_nm, color=C_SPRING, lw=0.9, label="τ_s (spring)")
            if has["brake"]:
                ax.plot(t, r.brake_torque_nm, color=C_BRAKE, lw=0.9, label="τ_b (MR brake)")
            if has["motor"]:
                ax.plot(t, r.motor_torque_nm, color=C_MOTOR, lw=0.9, label="τ_m (motor)")
            ax.plot(
                t,
                r.sbw_torque_nm,
                color=C_SBW,
                lw=1.1,
                ls=(0, (4, 2)),
                label="τ_sbw = τ_s + τ_b + τ_m (rendered)",
            )
            ax.axhline(0.0, color="#000000", lw=0.6, zorder=0)
            m = r.metrics
            ax.set_title(
                f"{r.trace.name} ({pick.reason}): PI {m.pi_nm2:.3g} N·m², "
                f"energy {m.energy_j:.4g} J",
                loc="left",
            )
            ax.set_ylabel("torque (N·m)")
            ax.set_xlim(t[0], t[-1])
        axes[-1].set_xlabel("time (s)")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(
            handles, labels, loc="outside upper center", ncols=min(len(labels), 5), frameon=False
        )
        return fig


_QUADRANTS = (  # (x sign, y sign, name, text)
    (1, 1, "Q1", "P = τ·ω > 0\nbrake can supply"),
    (-1, 1, "Q2", "P < 0\nspring or motor only"),
    (-1, -1, "Q3", "P > 0\nbrake can supply"),
    (1, -1, "Q4", "P < 0\nspring or motor only"),
)


def torque_rate_figure(results: Sequence, picks: Sequence[ProblemPick]) -> Figure:
    """Required torque against steering rate with the four power quadrants (thesis Fig. 32).

    Plots τ_req and, where the design has a spring, τ_req − τ_s against ω in
    deg/s, one panel per picked problem.  Limits are symmetric so the axes
    cross at zero in the middle; the quadrants of positive power (1 and 3,
    where a dissipative brake can make the torque) are shaded green, those of
    negative power (2 and 4: only a spring or a motor) orange.  The legend
    gives the peak torque and peak mechanical power of each curve.

    Parameters
    ----------
    results : sequence of AllocationResult
        The chosen design's allocations.
    picks : sequence of ProblemPick
        Which of them to draw.
    """
    with mpl.rc_context(_RC):
        n = len(picks)
        fig = _new_figure(_WIDTH_IN, 4.9 if n > 1 else 5.4)
        axes = fig.subplots(1, n, squeeze=False)[0]
        for ax, pick in zip(axes, picks, strict=True):
            r = results[pick.index]
            w_deg = np.degrees(np.asarray(r.trace.steer_rate_rad_s))
            w_rad = np.asarray(r.trace.steer_rate_rad_s)
            tau = np.asarray(r.trace.torque_nm)
            curves = [("τ_req", tau, C_MOTOR)]
            if r.design.spring is not None:
                k_deg = r.design.spring_rate_nm_per_rad * np.pi / 180.0
                curves.append(
                    (f"τ_req − τ_s (spring {k_deg:.3g} N·m/deg)", tau - r.spring_torque_nm, C_SBW)
                )
            xmax = float(np.max(np.abs(w_deg))) * 1.08 or 1.0
            ymax = max(float(np.max(np.abs(c[1]))) for c in curves) * 1.12 or 1.0
            for sx, sy, _, _ in _QUADRANTS:
                colour = "#2ca02c" if sx * sy > 0 else "#ff7f0e"
                ax.add_patch(
                    Rectangle(
                        (0, 0),
                        sx * xmax,
                        sy * ymax,
                        facecolor=colour,
                        alpha=0.07,
                        edgecolor="none",
                        zorder=0,
                    )
                )
            for label, y, colour in curves:
                p = np.abs(y * w_rad)
                ax.plot(
                    w_deg,
                    y,
                    color=colour,
                    lw=0.8,
                    alpha=0.9,
                    label=f"{label}: peak {np.max(np.abs(y)):.2f} N·m, peak |P| {np.max(p):.2f} W",
                )
            ax.axhline(0.0, color="#000000", lw=1.0, zorder=1)
            ax.axvline(0.0, color="#000000", lw=1.0, zorder=1)
            ax.set_xlim(-xmax, xmax)
            ax.set_ylim(-ymax, ymax)
            for sx, sy, name, text in _QUADRANTS:
                ax.text(
                    0.5 + sx * 0.485,
                    0.5 + sy * 0.485,
                    f"{name}  {text}",
                    transform=ax.transAxes,
                    ha="right" if sx > 0 else "left",
                    va="top" if sy > 0 else "bottom",
                    fontsize=7.5,
                    color="#2b6e2b" if sx * sy > 0 else "#a35200",
                    zorder=3,
                    bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "none", "alpha": 0.8},
                )
            ax.set_title(f"{r.trace.name} ({pick.reason})", loc="left")
            ax.set_xlabel("steering-wheel rate ω (deg/s)")
            ax.set_ylabel("torque (N·m)")
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False, fontsize=7.5)
        return fig


# -------------------------------------------------------------------------- energy bars
def _energy_text(v: float) -> str:
    return f"{v:,.0f} J" if v >= 1000 else f"{v:.3g} J"


def energy_bars_figure(rows: pd.DataFrame, group_titles: dict[str, str] | None = None) -> Figure:
    """Brake and motor electrical energy per design, log scale (thesis Figures 47–49).

    Horizontal grouped bars, one row per design, so that long design ids stay
    readable; each group of rows opens with a bold heading row.  Zero energies
    have no bar (a log axis has no zero); a design without any electrical
    energy says so in its row.

    Parameters
    ----------
    rows : DataFrame
        One row per design, top to bottom: ``label`` (the tick text),
        ``group`` (rows of a group are contiguous), ``brake_energy_j`` and
        ``motor_energy_j``.
    group_titles : dict, optional
        Heading of each group (the group's name by default).
    """
    titles = dict(group_titles or {})
    groups = rows["group"].astype(str).to_numpy()
    starts = (
        np.flatnonzero(np.r_[True, groups[1:] != groups[:-1]])
        if len(rows)
        else np.array([], dtype=int)
    )
    # each group's heading takes one row: design k sits at k + (number of headings so far)
    yb = np.arange(len(rows), dtype=float) + np.searchsorted(
        starts, np.arange(len(rows)), side="right"
    )
    heads_y = starts + np.arange(len(starts), dtype=float)
    n_rows = len(rows) + len(starts)
    with mpl.rc_context(_RC):
        fig = _new_figure(_WIDTH_IN, 0.3 * max(n_rows, 3) + 1.2)
        ax = fig.add_subplot()
        eb = rows["brake_energy_j"].to_numpy(dtype=float)
        em = rows["motor_energy_j"].to_numpy(dtype=float)
        both = np.concatenate([eb, em])
        pos = both[np.isfinite(both) & (both > 0)]
        h = 0.4
        if pos.size:
            scale = axis_scale("energy_j", pos, decades=-1.0)
            lo = (
                scale.clip_at
                if scale.clip_at is not None
                else 10.0 ** math.floor(math.log10(pos.min()))
            )
            hi = float(pos.max()) * 14.0
            ax.set_xscale("log")
            ax.set_xlim(lo, hi)
            for vals, off, colour, name in (
                (eb, -h / 2, C_BRAKE, "MR brake"),
                (em, h / 2, C_MOTOR, "motor"),
            ):
                show = np.isfinite(vals) & (vals > 0)
                drawn = np.maximum(vals[show], lo)
                ax.barh(
                    yb[show] + off,
                    drawn - lo,
                    left=lo,
                    height=h,
                    color=colour,
                    label=name,
                    zorder=2,
                )
                for yv, v, d in zip(yb[show] + off, vals[show], drawn, strict=True):
                    ax.text(d * 1.12, yv, _energy_text(v), va="center", fontsize=7, zorder=3)
            none = ~((np.isfinite(eb) & (eb > 0)) | (np.isfinite(em) & (em > 0)))
            for yv in yb[none]:
                ax.text(
                    lo * 1.15,
                    yv,
                    "no electrical energy (0 J)",
                    va="center",
                    fontsize=7.5,
                    color="#555555",
                )
            ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=2, frameon=False)
            ax.set_xlabel("electrical energy, mean over the study's problems (J, log)")
        else:
            ax.text(
                0.5,
                0.5,
                "no design here uses electrical energy",
                transform=ax.transAxes,
                ha="center",
                va="center",
            )
            ax.set_xlabel("electrical energy (J)")
        labels = rows["label"].astype(str).tolist()
        heads = [titles.get(groups[k], groups[k]) for k in starts]
        ax.set_yticks(np.concatenate([yb, heads_y]), labels + heads)
        for tick in ax.get_yticklabels()[len(labels) :]:
            tick.set_fontweight("bold")
            tick.set_fontsize(8.5)
        for y in heads_y[1:]:
            ax.axhline(y - 0.5, color="#777777", lw=0.7, ls=(0, (3, 2)))
        ax.tick_params(axis="y", length=0)
        ax.set_ylim(n_rows - 0.5, -0.5)
        ax.grid(axis="y", visible=False)
        return fig
