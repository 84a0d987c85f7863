#!/usr/bin/python3
"""Turns a `pdlee study` folder into the paper's plots, picture montages and a report.

usage: tools/study_report.py OUT [--check-trends] [--no-plots]

Reads what `pdlee study` writes:
  OUT/study.json   the manifest: axes (labels, SI values, display units), plot (x, series, panels),
                   figures (metric, display unit, label, paper figure, stated trend), pictures, cases
  OUT/study.csv    one row per case: status, wall_seconds and the metrics in SI units
  OUT/impacts.csv  (repeated-impact studies) one row per case and impact: the metrics after it
  OUT/<case dir>/images/<picture>.png   each case's pictures (where `pdlee run` writes them)
and writes
  OUT/plots/<figure>.png        one per figure, in the form of the paper's (x in the axis' display
                                unit, y in the figure's, a line per series, a column per panel)
  OUT/plots/figures.png         all figures in one grid
  OUT/plots/pictures_<name>.png the cases' pictures side by side (Figs. 15, 18, 21, 22, 25, 28)
  OUT/plots/plot_data.json      the points each plot draws (display units), for replotting
  OUT/report.md                 the cases table, the plots, the montages and the trend verdicts

Only completed cases are plotted and judged; the others (pending, failed, interrupted) are listed
in the table. A case missing from study.csv is read from its own summary.json when that exists (a
study still running).

--check-trends  prints, for every figure whose paper states a trend, whether each line follows it,
                and exits 1 when some line does not (monotone in the stated direction, ties
                allowed), 0 otherwise. This needs no matplotlib.
--no-plots      writes report.md without plots or montages.

Exit codes: 0 done; 1 a stated trend does not hold (--check-trends only); 2 the folder cannot be
read; 3 matplotlib is missing (report.md is still written, without images; without
--check-trends only: with it the trend verdict decides).
"""
import csv
import importlib
import json
import math
import os
import re
import sys

# --------------------------------------------------------------------------------------------
# Units: display unit -> factor to SI (value_display = value_SI / factor)

_PREFIX = {"G": 1e9, "M": 1e6, "k": 1e3, "h": 1e2, "c": 1e-2, "m": 1e-3, "u": 1e-6, "µ": 1e-6, "μ": 1e-6,
           "n": 1e-9, "p": 1e-12}
# base symbols and their factor to SI (g: the SI unit is kg)
_BASE = {"m": 1.0, "s": 1.0, "g": 1e-3, "N": 1.0, "Pa": 1.0, "J": 1.0, "W": 1.0, "Hz": 1.0, "rad": 1.0,
         "K": 1.0, "deg": math.pi / 180, "°": math.pi / 180, "min": 60.0, "h": 3600.0, "bar": 1e5}
_DIMENSIONLESS = {"", "-", "1", "none"}


def unit_factor(unit):
    """The factor from `unit` to SI (mg -> 1e-6, MPa -> 1e6, mm^2 -> 1e-6, deg -> pi/180, um/us ->
    1e-6, km/h -> 1/3.6), or None for a unit this does not know. Products with '*' or '.', quotients
    with '/', powers with '^n' or a trailing digit (mm2) or ²/³."""
    if unit is None:
        return 1.0
    u = unit.strip()
    if u in _DIMENSIONLESS:
        return 1.0
    if u == "%":
        return 0.01
    u = u.replace("²", "^2").replace("³", "^3")
    total, sign = 1.0, 1
    for tok in re.split(r"([/*·])", u):
        tok = tok.strip()
        if tok in ("/",):
            sign = -1
            continue
        if tok in ("*", "·", "1"):
            continue
        if not tok:
            return None
        m = re.fullmatch(r"([A-Za-zµμ°]+)\^?(-?\d+)?", tok)
        if not m:
            return None
        sym, power = m.group(1), int(m.group(2) or 1)
        f = _base_factor(sym)
        if f is None:
            return None
        total *= f ** (power * sign)
    return total


def _base_factor(sym):
    if sym in _BASE:
        return _BASE[sym]
    if len(sym) > 1 and sym[0] in _PREFIX and sym[1:] in _BASE and sym[1:] not in ("deg", "°", "min", "h"):
        return _PREFIX[sym[0]] * _BASE[sym[1:]]
    return None


def pretty_unit(unit):
    """The unit as a plot shows it: um -> µm, us -> µs, mm^2 -> mm², deg -> °."""
    if not unit or unit.strip() in _DIMENSIONLESS:
        return ""
    u = unit.strip()
    u = re.sub(r"\bu(?=[a-zA-Z])", "µ", u)
    u = u.replace("^2", "²").replace("^3", "³")
    u = re.sub(r"(?<=[a-zA-Z])2\b", "²", u)
    u = re.sub(r"(?<=[a-zA-Z])3\b", "³", u)
    if u == "deg":
        u = "°"
    return u


def with_unit(label, unit):
    p = pretty_unit(unit)
    return f"{label} ({p})" if p else label


def fmt_num(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, float) and v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return f"{v:.{digits}g}"


def to_float(cell):
    """A CSV or JSON cell as a float; empty, null, non-numeric -> nan."""
    if cell is None:
        return math.nan
    if isinstance(cell, (int, float)) and not isinstance(cell, bool):
        return float(cell)
    try:
        return float(str(cell).strip())
    except ValueError:
        return math.nan


def finite(v):
    return isinstance(v, float) and math.isfinite(v)


# --------------------------------------------------------------------------------------------
# Reading the study folder


class StudyError(Exception):
    pass


class Axis:
    def __init__(self, j, where):
        if "name" not in j:
            raise StudyError(f"{where}: an axis without a 'name'")
        self.name = j["name"]
        self.label = j.get("label") or self.name
        self.unit = j.get("unit") or ""
        self.factor = unit_factor(self.unit)
        self.warning = None
        if self.factor is None:
            self.warning = f"axis {self.name}: unit {self.unit!r} not known; its SI values are shown as they are"
            self.factor = 1.0
        self.values = []  # [(label, text, numeric SI or None)]
        for k, v in enumerate(j.get("values") or []):
            if isinstance(v, dict):
                lab = str(v.get("label", v.get("text", k)))
                num = v.get("numeric")
                self.values.append((lab, str(v.get("text", lab)), None if num is None else to_float(num)))
            else:  # a bare label (tolerated)
                self.values.append((str(v), str(v), None))
        self.numeric = bool(self.values) and all(n is not None and math.isfinite(n) for _, _, n in self.values)

    def index(self, label):
        for k, (lab, _, _) in enumerate(self.values):
            if lab == label:
                return k
        return len(self.values)

    def display(self, label):
        """The value as a plot or caption shows it: '30 m/s', '45°', 'literature'."""
        for lab, _, num in self.values:
            if lab == label:
                if num is not None and math.isfinite(num) and self.unit:
                    p = pretty_unit(self.unit)
                    sep = "" if p in ("°", "%") else " "
                    return f"{fmt_num(num / self.factor)}{sep}{p}"
                return lab
        return label

    def x_of(self, label, numeric):
        """Where a value sits on x: its display number when the axis is numeric, else its index."""
        if self.numeric:
            if numeric is None or not math.isfinite(numeric):  # (the case's own value, else its axis value's)
                numeric = next((n for lab, _, n in self.values if lab == label), math.nan)
            return numeric / self.factor
        return float(self.index(label))

    def cell(self, label):
        """The value in the cases table, whose header has the unit: '30', 'literature'."""
        for lab, _, num in self.values:
            if lab == label and num is not None and math.isfinite(num) and self.unit:
                return fmt_num(num / self.factor)
        return label


class Figure:
    def __init__(self, j, where):
        if "y" not in j:
            raise StudyError(f"{where}: a figure without 'y'")
        self.y = j["y"]
        self.unit = j.get("unit") or ""
        self.label = j.get("label") or self.y
        self.paper = j.get("paper") or ""
        self.trend = j.get("trend")
        if self.trend not in (None, "increasing", "decreasing"):
            raise StudyError(f"{where}: trend {self.trend!r} (increasing, decreasing or null)")
        self.factor = unit_factor(self.unit)
        self.warning = None
        if self.factor is None:
            self.warning = f"figure {self.y}: unit {self.unit!r} not known; its SI values are shown as they are"
            self.factor = 1.0
        self.slug = ""

    def title(self):
        return f"{self.paper}: {self.label}" if self.paper else self.label


class Case:
    def __init__(self, j):
        self.name = j.get("name", "")
        self.dir = j.get("dir") or self.name
        self.axes = {k: str(v) for k, v in (j.get("axes") or {}).items()}
        self.numeric = {k: (None if v is None else to_float(v)) for k, v in (j.get("numeric") or {}).items()}
        self.status = j.get("status") or "pending"
        self.wall = math.nan
        self.metrics = {}  # name -> float (SI)
        self.impacts = []  # [(impact number, {metric: float})]
        self.source = None  # where the metrics came from


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def load(out):
    path = os.path.join(out, "study.json")
    try:
        with open(path) as f:
            j = json.load(f)
    except FileNotFoundError:
        raise StudyError(f"{path}: not found (is {out} a `pdlee study` folder?)")
    except json.JSONDecodeError as e:
        raise StudyError(f"{path}: line {e.lineno}: {e.msg}")
    s = {"name": j.get("name") or os.path.basename(os.path.abspath(out)), "description": j.get("description") or "",
         "study_file": j.get("study_file") or "", "scenario": j.get("scenario") or "", "scale": j.get("scale"),
         "notes": []}
    s["axes"] = [Axis(a, f"{path}: axes[{k}]") for k, a in enumerate(j.get("axes") or [])]
    names = [a.name for a in s["axes"]]
    plot = j.get("plot") or {}
    x = plot.get("x") or (names[0] if names else None)
    if x not in names and x != "impact":
        raise StudyError(f"{path}: plot.x {x!r} is not an axis ({', '.join(names) or 'none'}) nor 'impact'")
    series = list(plot.get("series") or [])
    panels = plot.get("panels")
    for a in series + ([panels] if panels else []):
        if a not in names:
            raise StudyError(f"{path}: plot axis {a!r} is not an axis ({', '.join(names)})")
    if x in series or (panels and (panels == x or panels in series)):
        raise StudyError(f"{path}: plot names an axis twice (x {x!r}, series {series}, panels {panels!r})")
    # axes the plot does not name would put several cases on one point: they become series too
    extra = [n for n in names if n not in series and n != x and n != panels]
    if extra and x != "impact":
        s["notes"].append(f"axes not named by plot ({', '.join(extra)}) are drawn as series")
        series += extra
    s["x"], s["series"], s["panels"] = x, series, panels
    s["figures"] = [Figure(f, f"{path}: figures[{k}]") for k, f in enumerate(j.get("figures") or [])]
    used = set()
    for f in s["figures"]:
        base = re.sub(r"[^A-Za-z0-9]+", "", f.paper.replace("Fig.", "fig").replace("Figure", "fig")).lower()
        slug = re.sub(r"[^A-Za-z0-9_.-]+", "_", (base + "_" if base else "") + f.y)
        k, u = 2, slug
        while u in used:
            u, k = f"{slug}_{k}", k + 1
        used.add(u)
        f.slug = u
    s["pictures"] = [str(p) for p in (j.get("pictures") or [])]
    s["cases"] = [Case(c) for c in (j.get("cases") or [])]
    for a in s["axes"]:
        if a.warning:
            s["notes"].append(a.warning)
    for f in s["figures"]:
        if f.warning:
            s["notes"].append(f.warning)

    by_name = {c.name: c for c in s["cases"]}
    csv_path = os.path.join(out, "study.csv")
    if os.path.exists(csv_path):
        for row in read_csv(csv_path):
            c = by_name.get(row.get("case"))
            if c is None:
                s["notes"].append(f"study.csv: case {row.get('case')!r} is not in study.json; left out")
                continue
            if row.get("status"):
                c.status = row["status"]  # (the table is rewritten as cases finish)
            c.wall = to_float(row.get("wall_seconds"))
            c.metrics = {k: to_float(v) for k, v in row.items() if k not in ("case", "status", "wall_seconds")}
            c.source = "study.csv"
    else:
        s["notes"].append("study.csv not found: metrics read from the cases' summary.json")
    for c in s["cases"]:  # a case not (yet) in study.csv: its own summary.json, if any
        if c.source is None:
            read_summary(out, c)
    imp_path = os.path.join(out, "impacts.csv")
    s["has_impacts"] = os.path.exists(imp_path)
    if s["has_impacts"]:
        for row in read_csv(imp_path):
            c = by_name.get(row.get("case"))
            n = to_float(row.get("impact"))
            if c is None or not finite(n):
                continue
            c.impacts.append((int(n), {k: to_float(v) for k, v in row.items() if k not in ("case", "impact")}))
        for c in s["cases"]:
            c.impacts.sort(key=lambda t: t[0])
    if x == "impact" and not s["has_impacts"]:
        s["notes"].append("plot.x is 'impact' but impacts.csv is missing: nothing to plot")
    return s


def read_summary(out, c):
    p = os.path.join(out, c.dir, "summary.json")
    if not os.path.exists(p):
        return
    try:
        with open(p) as f:
            j = json.load(f)
    except (OSError, json.JSONDecodeError):
        return
    c.status = j.get("status") or c.status
    c.metrics = {k: to_float(v) for k, v in (j.get("metrics") or {}).items() if not isinstance(v, (dict, list, str))}
    imp = (j.get("impactors") or [{}])[0] or {}
    for k in ("restitution_normal", "peak_contact_force", "rebound_speed"):
        if k in imp:
            c.metrics[k] = to_float(imp[k])
    if "stop_time" in j:
        c.metrics["stop_time"] = to_float(j["stop_time"])
    c.wall = to_float((j.get("timing") or {}).get("wall_s"))
    c.source = "summary.json"
    if not c.impacts and isinstance(j.get("impacts"), list):
        for k, rec in enumerate(j["impacts"]):
            m = rec.get("metrics", rec) if isinstance(rec, dict) else {}
            c.impacts.append((k + 1, {a: to_float(b) for a, b in m.items() if not isinstance(b, (dict, list, str))}))


# --------------------------------------------------------------------------------------------
# What each figure draws: lines of (x, y) points per panel


def axis_by_name(s, name):
    for a in s["axes"]:
        if a.name == name:
            return a
    return None


def panel_values(s):
    """[(panel label or None, caption)]"""
    if not s["panels"]:
        return [(None, "")]
    a = axis_by_name(s, s["panels"])
    return [(lab, f"{a.label}: {a.display(lab)}") for lab, _, _ in a.values]


def series_key(s, c):
    return tuple(c.axes.get(n, "") for n in s["series"])


def series_caption(s, key):
    parts = [axis_by_name(s, n).display(v) for n, v in zip(s["series"], key)]
    return ", ".join(parts) if parts else ""


def series_order(s, key):
    return tuple(axis_by_name(s, n).index(v) for n, v in zip(s["series"], key))


def figure_lines(s, fig):
    """{panel label: [line]}, a line being {"label", "key", "points": [(x, y, case name)]} in display
    units, x sorted; only completed cases, only finite values."""
    out = {}
    done = [c for c in s["cases"] if c.status == "completed"]
    for plab, _ in panel_values(s):
        cases = [c for c in done if plab is None or c.axes.get(s["panels"]) == plab]
        lines = []
        if s["x"] == "impact":
            # one line per case: the metric after each impact
            others = [a.name for a in s["axes"] if a.name != s["panels"]]
            for c in cases:
                pts = [(float(n), m.get(fig.y, math.nan) / fig.factor, c.name) for n, m in c.impacts]
                pts = [p for p in pts if finite(p[1])]
                cap = ", ".join(axis_by_name(s, n).display(c.axes.get(n, "")) for n in others) or c.name
                if pts:
                    lines.append({"label": cap, "key": c.name, "points": pts})
        else:
            xa = axis_by_name(s, s["x"])
            groups = {}
            for c in cases:
                groups.setdefault(series_key(s, c), []).append(c)
            for key in sorted(groups, key=lambda k: series_order(s, k)):
                pts = []
                for c in groups[key]:
                    xv = xa.x_of(c.axes.get(s["x"], ""), c.numeric.get(s["x"]))
                    yv = c.metrics.get(fig.y, math.nan) / fig.factor
                    if finite(xv) and finite(yv):
                        pts.append((xv, yv, c.name))
                pts.sort(key=lambda p: p[0])
                if pts:
                    lines.append({"label": series_caption(s, key), "key": "/".join(key), "points": pts})
        out[plab] = lines
    return out


# --------------------------------------------------------------------------------------------
# Trends


def ranks(v):
    """Average ranks (1-based), ties sharing their mean rank."""
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0.0] * len(v)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return r


def spearman(x, y):
    """Spearman's rank correlation (Pearson's of the average ranks); nan when either is constant or
    fewer than two points."""
    if len(x) < 2:
        return math.nan
    rx, ry = ranks(x), ranks(y)
    mx, my = sum(rx) / len(rx), sum(ry) / len(ry)
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    if sxx == 0 or syy == 0:
        return math.nan
    return sxy / math.sqrt(sxx * syy)


def judge(ys, trend):
    """How the values (in x order) follow `trend`: a dict with strict, monotone, opposite, flat, ok,
    verdict. Ties are exact equality (the metrics are summed or maxed the same way in every case,
    so equal values mean the same count of removed particles etc., not round-off)."""
    sign = 1 if trend == "increasing" else -1
    d = [sign * (b - a) for a, b in zip(ys, ys[1:])]
    r = {"n": len(ys), "strict": bool(d) and all(v > 0 for v in d), "monotone": all(v >= 0 for v in d),
         "opposite": bool(d) and all(v <= 0 for v in d) and any(v < 0 for v in d), "flat": bool(d) and all(v == 0 for v in d)}
    if len(ys) < 2:
        r.update(ok=True, verdict="too few points to judge")
    elif r["strict"]:
        r.update(ok=True, verdict="follows (strictly)")
    elif r["flat"]:
        r.update(ok=True, verdict="follows only trivially (all equal)")
    elif r["monotone"]:
        r.update(ok=True, verdict="follows (with ties)")
    elif r["opposite"]:
        r.update(ok=False, verdict="does not follow (the opposite trend)")
    else:
        r.update(ok=False, verdict="does not follow (not monotone)")
    return r


def trends(s, lines_of):
    """One row per figure with a stated trend and per line of each panel."""
    rows = []
    for fig in s["figures"]:
        if not fig.trend:
            continue
        pv = panel_values(s)
        for plab, pcap in pv:
            lines = lines_of[fig.slug].get(plab, [])
            if not lines:
                rows.append({"fig": fig, "panel": pcap, "line": "", "n": 0, "rho": math.nan,
                             **judge([], fig.trend), "verdict": "no completed cases"})
            for ln in lines:
                xs = [p[0] for p in ln["points"]]
                ys = [p[1] for p in ln["points"]]
                j = judge(ys, fig.trend)
                rows.append({"fig": fig, "panel": pcap, "line": ln["label"], "rho": spearman(xs, ys), **j})
    return rows


# --------------------------------------------------------------------------------------------
# Plots (matplotlib imported here only)

MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "*", "h"]


def colours(n):
    import matplotlib
    cmap = matplotlib.colormaps["viridis"] if hasattr(matplotlib, "colormaps") else matplotlib.cm.get_cmap("viridis")
    if n == 1:
        return [cmap(0.15)]
    return [cmap(v) for v in [0.9 * k / (n - 1) for k in range(n)]]  # (not the pale yellow end)


def share_y(lines_by_panel):
    """Panels share y when their values are of one magnitude: the largest |y| of each panel within a
    factor 10 of the others' (else a small panel would be a flat line at the bottom)."""
    tops = [max(abs(p[1]) for ln in lines for p in ln["points"]) for lines in lines_by_panel if lines]
    if len(tops) < 2:
        return True
    tops = [t for t in tops if t > 0]
    return not tops or max(tops) <= 10 * min(tops)


def draw_figure(s, fig, lines_by_panel, axes, colour_of, marker_of, legend=True, titles=True):
    """Draws one figure's panels on `axes` (one per panel value)."""
    xa = axis_by_name(s, s["x"]) if s["x"] != "impact" else None
    for ax, ((plab, pcap), lines) in zip(axes, lines_by_panel):
        for ln in lines:
            xs = [p[0] for p in ln["points"]]
            ys = [p[1] for p in ln["points"]]
            ax.plot(xs, ys, marker=marker_of[ln["key"]], color=colour_of[ln["key"]], markersize=6, linewidth=1.6,
                    label=ln["label"] or None)
        if xa is None:
            from matplotlib.ticker import MaxNLocator
            ax.set_xlabel("number of impacts")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        else:
            ax.set_xlabel(with_unit(xa.label, xa.unit))
            if xa.numeric:
                ticks = sorted({v[2] / xa.factor for v in xa.values})
                if len(ticks) <= 12:
                    ax.set_xticks(ticks)
                    ax.set_xticklabels([fmt_num(t, 3) for t in ticks])
            else:
                ax.set_xticks(range(len(xa.values)))
                ax.set_xticklabels([lab for lab, _, _ in xa.values], rotation=20 if len(xa.values) > 4 else 0)
                ax.set_xlim(-0.5, len(xa.values) - 0.5)
        ax.set_ylabel(with_unit(fig.label, fig.unit))
        ax.grid(True, alpha=0.35)
        if titles and pcap:
            ax.set_title(pcap, fontsize=10)
        if not lines:
            ax.text(0.5, 0.5, "no completed case", transform=ax.transAxes, ha="center", va="center", color="0.4")
        if legend and any(ln["label"] for ln in lines) and (len(lines) > 1 or s["series"] or s["x"] == "impact"):
            names = s["series"] if xa is not None else [a.name for a in s["axes"] if a.name != s["panels"]]
            ax.legend(fontsize=8, title=", ".join(axis_by_name(s, n).label for n in names) or None, title_fontsize=8)


def style_maps(s, lines_of):
    keys = []
    for fig_lines in lines_of.values():
        for lines in fig_lines.values():
            for ln in lines:
                if ln["key"] not in keys:
                    keys.append(ln["key"])
    cols = colours(max(1, len(keys)))
    return ({k: cols[i] for i, k in enumerate(keys)}, {k: MARKERS[i % len(MARKERS)] for i, k in enumerate(keys)})


def plot_all(s, out, lines_of):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pdir = os.path.join(out, "plots")
    os.makedirs(pdir, exist_ok=True)
    colour_of, marker_of = style_maps(s, lines_of)
    pv = panel_values(s)
    written = {}
    xname = "number of impacts" if s["x"] == "impact" else axis_by_name(s, s["x"]).label
    for fig in s["figures"]:
        lbp = [(p, lines_of[fig.slug].get(p[0], [])) for p in pv]
        shared = share_y([lines for _, lines in lbp])
        f, axes = plt.subplots(1, len(pv), figsize=(5.2 * len(pv), 4.2), sharey=shared, squeeze=False,
                               constrained_layout=True)
        draw_figure(s, fig, lbp, axes[0], colour_of, marker_of)
        f.suptitle(f"{fig.title()} against {xname}" + ("" if shared or len(pv) == 1 else " (y not shared)"),
                   fontsize=11)
        p = os.path.join(pdir, fig.slug + ".png")
        f.savefig(p, dpi=110)
        plt.close(f)
        written[fig.slug] = os.path.relpath(p, out)
    if s["figures"]:
        # the grid: a row per figure and a column per panel, or two columns of figures without panels
        n = len(s["figures"])
        if len(pv) > 1:
            rows, cols = n, len(pv)
        else:
            cols = 1 if n == 1 else 2
            rows = (n + cols - 1) // cols
        f, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 3.9 * rows), squeeze=False, constrained_layout=True)
        for k, fig in enumerate(s["figures"]):
            lbp = [(p, lines_of[fig.slug].get(p[0], [])) for p in pv]
            if len(pv) > 1:
                row = axes[k]
            else:
                row = [axes[k // cols][k % cols]]
            draw_figure(s, fig, lbp, row, colour_of, marker_of, legend=(k == 0), titles=True)
            for ax in row:
                ax.set_title((fig.paper + ": " if fig.paper else "") + (ax.get_title() or fig.label), fontsize=9)
        if len(pv) == 1:
            for k in range(n, rows * cols):  # (the odd figure's neighbour)
                axes[k // cols][k % cols].set_visible(False)
        f.suptitle(f"{s['name']}: {s['description']}" if s["description"] else s["name"], fontsize=11)
        p = os.path.join(pdir, "figures.png")
        f.savefig(p, dpi=100)
        plt.close(f)
        written["figures"] = os.path.relpath(p, out)
    return written


def montage_cells(s):
    """The montage's grid: columns = x values, rows = panel x series combinations; each cell
    (case or None, path or None)."""
    xa = axis_by_name(s, s["x"]) if s["x"] != "impact" else None
    by_axes = {}
    for c in s["cases"]:
        by_axes[tuple(sorted(c.axes.items()))] = c
    col_labels = [lab for lab, _, _ in xa.values] if xa else [None]
    rows = []
    if xa is None:  # impact studies: a row per case (its picture is itself a montage of the impacts)
        for c in s["cases"]:
            rows.append((c.name, [c]))
    else:
        others = [a for a in s["axes"] if a.name != xa.name]
        # rows: every combination of the other axes' values, panels outermost
        others.sort(key=lambda a: 0 if a.name == s["panels"] else 1)
        combos = [[]]
        for a in others:
            combos = [cb + [(a.name, lab)] for cb in combos for lab, _, _ in a.values]
        for cb in combos:
            cells = []
            for xl in col_labels:
                key = tuple(sorted(dict(cb + [(xa.name, xl)]).items()))
                cells.append(by_axes.get(key))
            cap = ", ".join(f"{axis_by_name(s, n).label}: {axis_by_name(s, n).display(v)}" for n, v in cb)
            rows.append((cap, cells))
    return xa, rows


def montage(s, out, picture):
    """Writes plots/pictures_<picture>.png; returns (relative path or None, notes)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    xa, rows = montage_cells(s)
    notes, imgs, letter = [], {}, 0
    for _, cells in rows:
        for c in cells:
            if c is None:
                continue
            p = os.path.join(out, c.dir, "images", picture + ".png")
            if os.path.exists(p):
                try:
                    im = mpimg.imread(p)
                    step = -(-im.shape[1] // 1200)  # (at most ~1200 px wide: a grid of large pictures fits in memory)
                    im = im[::step, ::step]
                    imgs[c.name] = (im * 255).round().astype("uint8") if im.dtype.kind == "f" else im
                except Exception as e:  # a truncated file of a running case
                    notes.append(f"{os.path.relpath(p, out)}: cannot be read ({e})")
            else:
                notes.append(f"{c.name}: no {os.path.relpath(p, out)}" + ("" if c.status == "completed" else f" ({c.status})"))
    if not imgs:
        return None, notes
    first = next(iter(imgs.values()))
    aspect = first.shape[0] / first.shape[1]
    ncol = max(len(cells) for _, cells in rows)
    cw = 4.2 if ncol <= 4 else 3.2
    f, axes = plt.subplots(len(rows), ncol, figsize=(cw * ncol, (cw * aspect + 0.45) * len(rows) + 0.4), squeeze=False,
                           constrained_layout=True)
    for r, (rcap, cells) in enumerate(rows):
        for k in range(ncol):
            ax = axes[r][k]
            ax.set_xticks([])
            ax.set_yticks([])
            for sp in ax.spines.values():
                sp.set_visible(False)
            c = cells[k] if k < len(cells) else None
            if c is None:
                ax.set_visible(False)
                continue
            cap = xa.display(c.axes.get(xa.name, "")) if xa else c.name
            if c.name in imgs:
                ax.imshow(imgs[c.name])
            else:  # a frame of the pictures' size
                ax.set_xlim(0, first.shape[1])
                ax.set_ylim(first.shape[0], 0)
                ax.set_aspect("equal")
                ax.text(0.5, 0.5, f"no picture\n({c.status})", ha="center", va="center", color="0.45", fontsize=9,
                        transform=ax.transAxes)
                for sp in ax.spines.values():
                    sp.set_visible(True)
                    sp.set_color("0.8")
            ax.set_xlabel(f"({chr(ord('a') + letter % 26)}) {cap}", fontsize=10)
            letter += 1
        if rcap and len(rows) > 1:
            axes[r][0].set_ylabel(rcap.replace(", ", ",\n"), fontsize=10)  # (one axis a line: a row is short)
    f.suptitle(f"{s['name']}: {picture}" + (f" against {xa.label}" if xa else ""), fontsize=11)
    p = os.path.join(out, "plots", f"pictures_{re.sub(r'[^A-Za-z0-9_.-]+', '_', picture)}.png")
    os.makedirs(os.path.dirname(p), exist_ok=True)
    dpi = max(80, min(200, int(first.shape[1] / cw)))  # about the pictures' own resolution
    f.savefig(p, dpi=dpi)
    plt.close(f)
    return os.path.relpath(p, out), notes


# --------------------------------------------------------------------------------------------
# The report


def md_cell(t):
    return str(t).replace("|", "\\|").replace("\n", " ")


def write_report(s, out, trend_rows, plots, montages, extra_notes):
    L = [f"# {s['name']}", ""]
    if s["description"]:
        L += [s["description"], ""]
    counts = {}
    for c in s["cases"]:
        counts[c.status] = counts.get(c.status, 0) + 1
    L += [f"- study file: `{s['study_file']}`" if s["study_file"] else "- study file: (not recorded)",
          f"- scenario: `{s['scenario']}`", f"- scale: {fmt_num(to_float(s['scale'])) or '1'} (target spacing factor)",
          f"- cases: {len(s['cases'])} (" + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())) + ")",
          "- axes: " + "; ".join(f"{a.label} (`{a.name}`): " + ", ".join(a.display(lab) for lab, _, _ in a.values)
                                 for a in s["axes"]), ""]
    L += ["## Cases", ""]
    head = ["case"] + [with_unit(a.label, a.unit) for a in s["axes"]] + ["status", "wall time (s)"]
    # where a case stopped (time.stop_when: settled ends it before time.end)
    stops = any(not math.isnan(c.metrics.get("stop_time", math.nan)) for c in s["cases"])
    if stops:
        head.append("stopped at (µs)")
    shown = []
    for f in s["figures"]:
        if f.y not in [g.y for g, _ in shown]:
            shown.append((f, with_unit(f.label, f.unit)))
    head += [h for _, h in shown]
    L += ["| " + " | ".join(md_cell(h) for h in head) + " |", "|" + "---|" * len(head)]
    for c in s["cases"]:
        cells = [f"`{c.name}`"]
        for a in s["axes"]:
            cells.append(a.cell(c.axes.get(a.name, "")))
        cells += [c.status, fmt_num(c.wall, 3)]
        if stops:
            cells.append(fmt_num(c.metrics.get("stop_time", math.nan) * 1e6, 4))
        for f, _ in shown:
            cells.append(fmt_num(c.metrics.get(f.y, math.nan) / f.factor))
        L.append("| " + " | ".join(md_cell(x) for x in cells) + " |")
    missing = [f.y for f in s["figures"] if not any(f.y in c.metrics for c in s["cases"])]
    if missing:
        L += ["", "Metrics no case has: " + ", ".join(f"`{m}`" for m in missing) + "."]
    L += [""]
    L += ["## Figures", ""]
    if plots:
        for f in s["figures"]:
            if f.slug in plots:
                L += [f"### {f.title()}", "", f"![{md_cell(f.title())}]({plots[f.slug]})", ""]
        if "figures" in plots:
            L += ["### All figures", "", f"![all figures]({plots['figures']})", ""]
    else:
        L += ["(no plots drawn: " + extra_notes.get("plots", "see the notes") + ")", ""]
    if s["pictures"]:
        L += ["## Pictures", ""]
        for pic in s["pictures"]:
            rel, notes = montages.get(pic, (None, []))
            L += [f"### {pic}", ""]
            if rel:
                L += [f"![{pic}]({rel})", ""]
            elif plots:
                L += ["(no case has this picture yet)", ""]
            else:
                L += ["(no montage drawn: " + extra_notes.get("plots", "") + ")", ""]
            for n in notes:
                L.append(f"- missing: {n}")
            if notes:
                L.append("")
    L += ["## Trends", ""]
    if not trend_rows:
        L += ["No figure states a trend.", ""]
    else:
        L += ["For each figure whose paper states a trend: whether pdlee's values, in the order of the x axis, "
              "follow it (monotone in the stated direction, ties allowed), with Spearman's rank "
              "correlation of x and y (+1: increasing, -1: decreasing).", ""]
        L += ["| figure | metric | stated trend | panel | line | points | strictly monotone | monotone | Spearman ρ | verdict |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for r in trend_rows:
            f = r["fig"]
            L.append("| " + " | ".join(md_cell(x) for x in [
                f.paper or "-", f"`{f.y}`", f.trend, r["panel"] or "-", r["line"] or "-", r["n"],
                "yes" if r["strict"] else "no", "yes" if r["monotone"] and r["n"] >= 2 else "no",
                fmt_num(r["rho"], 3) if finite(r["rho"]) else "-", ("✓ " if r["ok"] else "✗ ") + r["verdict"]]) + " |")
        bad = sum(1 for r in trend_rows if not r["ok"])
        L += ["", f"{len(trend_rows) - bad} of {len(trend_rows)} lines follow the paper's stated trend.", ""]
    notes = s["notes"] + [v for k, v in extra_notes.items() if k != "plots"]
    if notes:
        L += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(L))


def print_trends(trend_rows):
    if not trend_rows:
        print("study_report: no figure states a trend")
        return
    for r in trend_rows:
        f = r["fig"]
        where = " / ".join(x for x in (r["panel"], r["line"]) if x)
        rho = fmt_num(r["rho"], 3) if finite(r["rho"]) else "-"
        print(f"{'ok  ' if r['ok'] else 'FAIL'} {f.paper or f.y}: {f.y} {f.trend}" + (f" [{where}]" if where else "")
              + f": {r['verdict']} (n={r['n']}, Spearman {rho})")


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    flags = {a for a in argv[1:] if a.startswith("--")}
    unknown = flags - {"--check-trends", "--no-plots", "--help"}
    if "--help" in flags or len(args) != 1 or unknown:
        print(__doc__ if not unknown else f"unknown option {sorted(unknown)[0]}\n{__doc__}", file=sys.stderr)
        return 0 if "--help" in flags and not unknown else 2
    out = args[0]
    try:
        s = load(out)
    except StudyError as e:
        print(f"study_report: {e}", file=sys.stderr)
        return 2
    lines_of = {f.slug: figure_lines(s, f) for f in s["figures"]}
    trend_rows = trends(s, lines_of)
    plots, montages, extra, code = {}, {}, {}, 0
    if "--no-plots" in flags:
        extra["plots"] = "--no-plots"
    else:
        try:
            importlib.import_module("matplotlib")  # (only here: the trends need none)
        except ImportError:
            msg = ("matplotlib is missing: install python3-matplotlib (`sudo apt install python3-matplotlib` "
                   "or scripts/install-deps) and run tools/study_report.py with /usr/bin/python3")
            print(f"study_report: {msg}; writing report.md without images", file=sys.stderr)
            extra["plots"] = msg
            code = 3
        else:
            plots = plot_all(s, out, lines_of)
            for pic in s["pictures"]:
                montages[pic] = montage(s, out, pic)
    data = {f.slug: {"figure": f.y, "unit": f.unit, "paper": f.paper,
                     "panels": [{"panel": p, "lines": lines_of[f.slug].get(p, [])} for p, _ in panel_values(s)]}
            for f in s["figures"]}
    os.makedirs(os.path.join(out, "plots"), exist_ok=True)
    with open(os.path.join(out, "plots", "plot_data.json"), "w") as fh:
        json.dump(data, fh, indent=1)
    write_report(s, out, trend_rows, plots, montages, extra)
    print(f"study_report: wrote {os.path.join(out, 'report.md')}" + (f" and {len(plots)} plots, "
          f"{sum(1 for v in montages.values() if v[0])} montages in {os.path.join(out, 'plots')}" if plots else ""))
    if "--check-trends" in flags:
        print_trends(trend_rows)
        return 1 if any(not r["ok"] for r in trend_rows) else 0
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv))
