"""Summaries of a batch: median and spread per table cell beside the paper's value, JSON, Fig. 5 plot.

Spread is the interquartile range (25th–75th percentile), printed as ``median [q25–q75]``;
the JSON also carries p10/p90, mean and sd. Metrics are taken over solved runs; the
success rate over all runs of the cell. A grasp centroid distance of −1 means the
scenario disables the grasp measure (docs/algorithm.md §11) and is left out.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from hidex.bench.experiments import FIG5_VARIANTS, METRICS, Table

SPREAD = "IQR (25th-75th percentile)"
CELL = 21
PAPER = 11
LABEL = 26
COLUMNS_PER_BLOCK = 4
DISABLED_WHEN_NEGATIVE = ("grasp_centroid_distance",)


def _number(v) -> float | None:
    if v is None or v == "":
        return None
    try:
        x = float(v)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


def _solved(row: dict) -> bool:
    return str(row.get("solved")) == "True"


def describe(values: list[float]) -> dict | None:
    if not values:
        return None
    a = np.asarray(values, dtype=float)
    p10, q25, med, q75, p90 = np.percentile(a, [10, 25, 50, 75, 90])
    return {"n": len(a), "median": med, "q25": q25, "q75": q75, "p10": p10, "p90": p90,
            "mean": float(a.mean()), "sd": float(a.std(ddof=1)) if len(a) > 1 else 0.0}


def cell_summary(rows: list[dict], metrics: tuple[str, ...]) -> dict:
    solved = [r for r in rows if _solved(r)]
    out = {"runs": len(rows), "solved": len(solved),
           "success": len(solved) / len(rows) if rows else None}
    for m in metrics:
        if m != "success":
            values = [x for x in (_number(r.get(m)) for r in solved) if x is not None]
            out[m] = describe([x for x in values if x >= 0] if m in DISABLED_WHEN_NEGATIVE else values)
    return out


def summarise(table: Table, rows: list[dict]) -> list[dict]:
    out = []
    for col in table.columns:
        mine = [r for r in rows if r["group"] == col.group and r["variant"] == col.variant]
        out.append({"group": col.group, "variant": col.variant, "label": col.label,
                    "ours": cell_summary(mine, table.metrics), "paper": col.paper})
    return out


def _fmt(x: float) -> str:
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def format_cell(summary: dict, metric: str) -> str:
    if metric == "success":
        s = summary["success"]
        return "-" if s is None else f"{s:.2f} ({summary['solved']}/{summary['runs']})"
    d = summary.get(metric)
    if d is None:
        return "-"
    return f"{_fmt(d['median'])} [{_fmt(d['q25'])}-{_fmt(d['q75'])}]"


def format_table(table: Table, summaries: list[dict]) -> str:
    """The paper's layout (metric rows, one column per cell): ours ``median [IQR]`` | paper."""
    lines = [table.title, f"ours: median [{SPREAD}] over solved runs | paper"]
    for start in range(0, len(summaries), COLUMNS_PER_BLOCK):
        block = summaries[start:start + COLUMNS_PER_BLOCK]
        width = CELL + PAPER + 3
        lines.append("")
        lines.append(" " * LABEL + "".join(f"{s['label'][:width - 1]:<{width}}" for s in block))
        lines.append(" " * LABEL + "".join(f"{'ours':<{CELL}} | {'paper':<{PAPER}}" for _ in block))
        for m in table.metrics:
            cells = "".join(f"{format_cell(s['ours'], m):<{CELL}} | {s['paper'].get(m, '-'):<{PAPER}}"
                            for s in block)
            lines.append(f"{METRICS[m]:<{LABEL}}{cells}")
    return "\n".join(lines)


def write_json(path: Path, payload: dict) -> None:
    path.write_text(json.dumps(payload, indent=2, default=float) + "\n")


# ---- Fig. 5 ----
def fig5_summary(rows: list[dict]) -> list[dict]:
    """Per grid point and variant: planning-time and found-time stats, success, finger change."""
    points: dict[tuple[int, int], dict] = {}
    for r in rows:
        key = (int(r["steps"]), int(r["points"]))
        points.setdefault(key, {v: [] for v in FIG5_VARIANTS})[r["variant"]].append(r)
    out = []
    for (steps, n), by_variant in sorted(points.items(), key=lambda kv: kv[0][0] * math.log10(kv[0][1])):
        entry = {"steps": steps, "points": n, "search_space_log10": steps * math.log10(n)}
        for v, rs in by_variant.items():
            entry[v] = {
                "runs": len(rs),
                "success": sum(_solved(r) for r in rs) / len(rs) if rs else None,
                "time_limit_hit": sum(str(r.get("time_limit_hit")) == "True" for r in rs),
                "planning_time_s": describe([x for x in (_number(r["planning_time_s"]) for r in rs) if x is not None]),
                "solution_found_time_s": describe(
                    [x for x in (_number(r["solution_found_time_s"]) for r in rs) if x is not None]),
                "finger_change": describe([x for x in (_number(r["finger_change"]) for r in rs) if x is not None]),
            }
        out.append(entry)
    return out


def format_fig5(summary: list[dict]) -> str:
    head = (f"{'T':>3} {'N':>4} {'log10 N^T':>9}   "
            + "".join(f"{v + ' time (s)':<26}{'ok':>6}{'cut':>5}{'change':>8}   " for v in FIG5_VARIANTS))
    lines = ["Fig. 5: Level-2 planning time vs search-space size (cube slide, one point finger)",
             f"time: median [{SPREAD}] over all runs; ok = success rate; cut = runs stopped by the time limit; "
             "change = median total finger change", head]
    for e in summary:
        cells = ""
        for v in FIG5_VARIANTS:
            d = e.get(v)
            t = d["planning_time_s"] if d else None
            text = "-" if t is None else f"{_fmt(t['median'])} [{_fmt(t['q25'])}-{_fmt(t['q75'])}]"
            ch = d["finger_change"] if d else None
            ok = "-" if not d or d["success"] is None else f"{d['success']:.2f}"
            cut = d["time_limit_hit"] if d else 0
            cells += f"{text:<26}{ok:>6}{cut:>5}{'-' if ch is None else _fmt(ch['median']):>8}   "
        lines.append(f"{e['steps']:>3} {e['points']:>4} {e['search_space_log10']:>9.1f}   {cells}")
    return "\n".join(lines)


def plot_fig5(summary: list[dict], path: Path) -> None:
    """Log-log plot of planning time vs search-space size, median with IQR bars, per variant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {"relocation": "HiDex Level 2 (relocation selection)",
              "per_timestep": "w/o relocation selection (per timestep)"}
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for v, marker in zip(FIG5_VARIANTS, ("o", "s")):
        pts = [(e["search_space_log10"], e[v]["planning_time_s"]) for e in summary if e.get(v) and e[v]["planning_time_s"]]
        if not pts:
            continue
        x = np.array([10.0 ** p[0] for p in pts])
        med = np.array([p[1]["median"] for p in pts])
        lo = med - np.array([p[1]["q25"] for p in pts])
        hi = np.array([p[1]["q75"] for p in pts]) - med
        ax.errorbar(x, med, yerr=[lo, hi], fmt=marker, capsize=3, label=labels[v])
    cut = any(e[v]["time_limit_hit"] for e in summary for v in FIG5_VARIANTS if e.get(v))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("search-space size (#points ^ #timesteps)")
    ax.set_ylabel("planning time (s)")
    title = "Robot-contact planning on a cube slide"
    ax.set_title(title + (" (the highest points hit the time limit)" if cut else ""), fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
