"""Result figures (Figure 8 and its kin): one line per method through its means, its
interval drawn as an error bar at each point, the methods side by side around each x so
that their intervals do not hide one another; one colour per method in every figure of
every protocol (:data:`COLORS`), the legend outside the data."""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np

from guided_exploration.common.plotting import BANDS, pyplot, save
from guided_exploration.results.scoring import paired_differences

# Figure 8 as the paper drew it: its four estimators, and the baselines beside them.
FIGURE8 = ("uniform", "lex", "ba", "ba+lex", "random", "oracle", "oracle_upper")

# One colour per method, the same in every figure (Tableau 10 and its light tones; black
# for uniform, the reference every difference is taken from).
COLORS = {
    "uniform": "#000000",
    "lex": "#1f77b4",
    "ba": "#2ca02c",
    "ba+lex": "#d62728",
    "random": "#7f7f7f",
    "oracle": "#9467bd",
    "oracle_upper": "#c5b0d5",
    "majority": "#8c564b",
    "prior": "#e377c2",
    "lex_all": "#17becf",
    "norms": "#ff7f0e",
    "text": "#bcbd22",
    "text+lex": "#393b79",
}
# Methods without a colour of their own (e.g. lex[glove50] in Exp 1) draw one of these,
# chosen by a checksum of the name: the same in every figure and every run.
SPARE_COLORS = (
    "#637939",
    "#8c6d31",
    "#843c39",
    "#7b4173",
    "#3182bd",
    "#e6550d",
    "#31a354",
    "#756bb1",
    "#636363",
    "#de9ed6",
    "#e7ba52",
    "#6baed6",
    "#fd8d3c",
    "#74c476",
    "#9e9ac8",
    "#ad494a",
)


def color(method: str) -> str:
    """The method's colour (:data:`COLORS`, else a fixed one of :data:`SPARE_COLORS`)."""
    if method in COLORS:
        return COLORS[method]
    return SPARE_COLORS[zlib.crc32(method.encode()) % len(SPARE_COLORS)]


def linestyle(method: str) -> str:
    """Dashed for the upper bounds (they read the held-out objects), dotted for the
    no-skill majority, solid otherwise."""
    if method.endswith("_upper"):
        return "--"
    return ":" if method == "majority" else "-"


def band_limits(mean: float, low: float, high: float, limits: tuple[float, float] = (-1.0, 1.0)) -> tuple[float, float]:
    """A band's ends kept inside the metric's range ``limits``."""
    return max(limits[0], min(low, limits[1])), min(limits[1], max(high, limits[0]))


def band_series(
    rows, method: str, x: str, metric: str = "kappa", bands: str = "ci", limits: tuple[float, float] = (-1.0, 1.0)
) -> dict[str, list[tuple[float, float, float, float]]]:
    """(x, mean, low, high) points per method from a metrics series (columns ``method``,
    ``x``, ``metric``, ``ci_low``/``ci_high`` and ``<metric>_spread``): ``ci`` bands are
    the 95% interval of the mean over predicates, ``spread`` bands the authors' error bar
    (mean +- the per-predicate std, averaged); either is kept inside ``limits``."""
    if bands not in BANDS:
        raise ValueError(f"bands must be one of {sorted(BANDS)}, got {bands!r}")
    out = {}
    for name, group in rows.groupby(method, sort=False):
        points = []
        for _, row in group.sort_values(x).iterrows():
            mean = float(row[metric])
            if bands == "ci":
                low, high = float(row["ci_low"]), float(row["ci_high"])
            else:
                spread = float(row[f"{metric}_spread"])
                low, high = mean - spread, mean + spread
            points.append((float(row[x]), mean, *band_limits(mean, low, high, limits)))
        out[str(name)] = points
    return out


Series = dict[str, list[tuple[float, float, float, float]]]


def _x_values(panels: list[Series]) -> list[float]:
    return sorted({p[0] for series in panels for points in series.values() for p in points})


def _draw(ax, series: Series, log_x: bool, xs: list[float]) -> None:
    """Each method's line and error bars, shifted around each x by its rank among the
    panel's methods (on a log axis by a factor): a fraction of the closest two x apart."""
    steps = np.diff(np.log10(xs) if log_x else np.asarray(xs, dtype=float))
    width = 0.4 * (float(steps.min()) if len(steps) else 1.0) / max(len(series), 1)
    for i, (name, points) in enumerate(series.items()):
        x, mean, low, high = (np.array(v, dtype=float) for v in zip(*sorted(points)))
        shift = (i - (len(series) - 1) / 2) * width
        x = x * 10**shift if log_x else x + shift
        err = np.vstack([mean - low, high - mean]).clip(min=0)
        ax.errorbar(
            x,
            mean,
            yerr=err,
            color=color(name),
            ls=linestyle(name),
            marker="o",
            ms=3.5,
            lw=1.4,
            elinewidth=0.9,
            capsize=2,
            label=name,
        )


def _x_axis(ax, xs: list[float], log_x: bool) -> None:
    """Ticks at the x values, labelled as numbers; a log axis for budgets in seconds, which
    span 5 to 316 s (a budget of 0 s would have no place on it: symlog then)."""
    if log_x:
        positive = [x for x in xs if x > 0]
        if len(positive) == len(xs):
            ax.set_xscale("log")
        else:
            ax.set_xscale("symlog", linthresh=min(positive, default=1.0))
        ax.minorticks_off()
    ax.set_xticks(xs, [f"{x:g}" for x in xs])


def _legend(fig, axes) -> None:
    """One legend for the whole figure, right of the axes (outside every panel's data)."""
    handles: dict = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    fig.legend(
        handles.values(), handles.keys(), loc="upper left", bbox_to_anchor=(1.0, 0.88), fontsize=8, frameon=False
    )


def lines_with_bands(
    series: Series,
    path: str | Path,
    title: str,
    xlabel: str,
    ylabel: str = "Cohen's kappa",
    bands: str = "ci",
    log_x: bool = False,
    caption: str | None = None,
    zero: bool = False,
) -> None:
    """``series`` maps a method to (x, mean, low, high) points: a line through the means
    and error bars from low to high, drawn as given (:func:`band_series` and
    :func:`band_limits` already keep them inside the metric's range); the caption says
    what the bars are (``caption``, else :data:`BANDS` [``bands``]); ``log_x`` a log x
    axis (budgets); ``zero`` a line at 0 (differences)."""
    panels({"": series}, path, title, xlabel, [ylabel], bands, log_x=log_x, caption=caption, zero=zero, size=(6.5, 4.5))


def panels(
    panels: dict[str, Series],
    path: str | Path,
    title: str,
    xlabel: str,
    ylabel: str | list[str] = "Cohen's kappa",
    bands: str = "ci",
    rows: int = 1,
    log_x: bool = False,
    caption: str | None = None,
    zero: bool = False,
    size: tuple[float, float] | None = None,
) -> None:
    """Panels (e.g. one per predicate type) in ``rows`` rows, each like
    :func:`lines_with_bands`; a row shares its y axis, and ``ylabel`` may name each row's
    metric (a list)."""
    plt = pyplot()
    cols = -(-len(panels) // rows)
    ylabels = [ylabel] * rows if isinstance(ylabel, str) else list(ylabel)
    fig, axes = plt.subplots(
        rows, cols, figsize=size or (max(4.2 * cols, 6.0), 3.8 * rows), sharey="row", squeeze=False
    )
    xs = _x_values(list(panels.values()))
    for ax, (name, series) in zip(axes.flat, panels.items()):
        _draw(ax, series, log_x, xs)
        _x_axis(ax, xs, log_x)
        if zero:
            ax.axhline(0.0, color=COLORS["uniform"], lw=0.8)
        ax.set_title(name, fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels) :]:
        ax.set_visible(False)
    for r in range(rows):
        axes[r][0].set_ylabel(ylabels[r])
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    _legend(fig, axes.flat)
    fig.suptitle(f"{title}\n{caption or BANDS[bands]}", fontsize=9)
    fig.tight_layout()
    save(fig, path, tight=True)


def grouped_bars(
    values: dict[str, dict[str, float]], path: str | Path, title: str, ylabel: str = "Cohen's kappa"
) -> None:
    """One group of bars per category (e.g. predicate), one bar per series (e.g. method)."""
    plt = pyplot()
    series = list(values)
    categories = list(dict.fromkeys(c for v in values.values() for c in v))
    width = 0.8 / max(len(series), 1)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(categories) + 2), 4.0))
    for i, name in enumerate(series):
        xs = [j + (i - (len(series) - 1) / 2) * width for j in range(len(categories))]
        ax.bar(xs, [values[name].get(c, float("nan")) for c in categories], width, label=name, color=color(name))
    ax.set_xticks(range(len(categories)), categories, rotation=30, ha="right")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    _legend(fig, [ax])
    fig.tight_layout()
    save(fig, path, tight=True)


def comparison_series(
    differences: dict, methods, baseline: str = "uniform", limits: tuple[float, float] = (-2.0, 2.0)
) -> Series:
    """(level, difference, low, high) per method of ``methods`` from
    scoring.paired_differences (the mean over predicates of the per-predicate difference
    from ``baseline`` and its paired bootstrap interval), kept inside ``limits``."""
    out: Series = {}
    for (name, level), against in differences.items():
        if name in methods and baseline in against:
            c = against[baseline]
            out.setdefault(name, []).append(
                (float(level), c["diff"], *band_limits(c["diff"], c["ci_low"], c["ci_high"], limits))
            )
    return {m: sorted(out[m]) for m in methods if m in out}


def budget_figures(
    rows,
    per_predicate,
    folder: Path,
    title: str,
    primary: str,
    metric_name: str,
    bands: str = "ci",
    seed: int = 0,
    figure8_budgets=None,
) -> None:
    """A budget protocol's figures in ``folder``, from its plot series ``rows`` and its
    per-predicate table: ``kappa_by_budget.png`` (Figure 8: :data:`FIGURE8`, at
    ``figure8_budgets`` when given, as the paper drew it at its three),
    ``kappa_by_budget_others.png`` (the other estimators, uniform beside them),
    ``differences_vs_uniform.png`` (each estimator but the majority - uniform per budget,
    the ``primary`` metric and the AUC: scoring.paired_differences); these two at every budget."""
    series = band_series(rows, "estimator", "budget", primary, bands)
    xlabel = "time budget per object (s, log scale)"
    paper = {m: series[m] for m in FIGURE8 if m in series}
    others = {m: s for m, s in series.items() if m not in FIGURE8}
    shown = rows if figure8_budgets is None else rows[rows["budget"].isin([float(b) for b in figure8_budgets])]
    figure8 = band_series(shown, "estimator", "budget", primary, bands)
    lines_with_bands(
        {m: figure8[m] for m in paper if m in figure8},
        folder / "kappa_by_budget.png",
        f"{title}: Figure 8, {metric_name} by budget",
        xlabel,
        metric_name,
        bands,
        log_x=True,
    )
    if others:
        reference = {"uniform": series["uniform"]} if "uniform" in series else {}
        lines_with_bands(
            reference | others,
            folder / "kappa_by_budget_others.png",
            f"{title}: the other estimators, {metric_name} by budget",
            xlabel,
            metric_name,
            bands,
            log_x=True,
        )
    if "uniform" not in series:
        return
    keys = ["estimator", "budget"]
    # The majority is no estimator: its difference (the leave-one-out artefact, below 0) is
    # in the others' figure and would only stretch these axes; it has no AUC.
    estimators = [m for m in others if m != "majority"]
    groups = [
        (g, ms)
        for g, ms in (
            ("Figure 8's estimators", [m for m in paper if m != "uniform"]),
            ("the other estimators", estimators),
        )
        if ms
    ]
    metrics = [(metric_name, primary, (-2.0, 2.0)), *([("AUC", "auc", (-1.0, 1.0))] if "auc" in per_predicate else [])]
    grid = {}
    for label, value, limits in metrics:
        differences = paired_differences(per_predicate, keys, value, seed, baselines=("uniform",))
        for group, methods in groups:
            grid[f"{label}: {group} - uniform"] = comparison_series(differences, methods, "uniform", limits)
    panels(
        grid,
        folder / "differences_vs_uniform.png",
        f"{title}: paired differences against uniform",
        xlabel,
        [f"{label} difference" for label, _, _ in metrics],
        rows=len(metrics),
        log_x=True,
        zero=True,
        caption="bars: paired 95% bootstrap interval of the mean per-predicate difference (same predicates, same "
        "budget)",
    )
