#!/usr/bin/python3
"""Report of a rubble study: figures per run, statistics per variant, plots, report.md and a
self-contained report.html.

usage: study_report.py STUDY_DIR

Reads STUDY_DIR/study.json (written by `rubble study`) and, for each run whose status is
"done", the summary.json, timeseries.csv and psd.csv in its folder. Writes STUDY_DIR/report/:

  figures.csv      every figure of every done run, long form: run,variant,replicate,figure,value
  summary.csv      per variant and figure: n, mean, sample sd (n - 1), min, max
  table7.csv       (with report.table7) the paper's plant and EDEM rows, rubble's mean and sd
  mass.csv         (with report.mass) stabilisation time, mass held, relative mass per variant
  sensitivity.csv  (with report.sensitivity) change of each figure at each factor's low/high
  psd_<k>.png, mass.png, relative_mass.png, power.png, tornado.png, breakage_generations.png
  report.md, report.html (the same content; the HTML embeds its images and needs no network)

Runs that are not "done" (failed, pending, interrupted) and done runs whose summary.json
cannot be read are listed in the report as missing; they never stop it.

Every file is written as <name>.part and then renamed into place, so a reader never sees a
half-written file. Exit status 0 on success, 2 when study.json is missing or malformed, with
one line on stderr: "study_report: <file>: <what is wrong>".

Runs with Debian's /usr/bin/python3 (numpy, matplotlib with the Agg backend).
"""
import base64
import csv
import html
import io
import json
import math
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 110
RUN_STATUSES = ("done", "failed", "pending", "interrupted")

# Figures every done run has (possibly None), in the order they are written. Figures that
# depend on the run (wear of each part, events of each breakage generation) are added to
# these, see Study.figure_names().
FIXED_FIGURES = [
    "d50_mm", "d80_mm", "feed_d50_mm", "feed_d80_mm", "degree50", "degree80",
    "stabilisation_time_s", "stabilisation_time_summary_s", "mass_held_kg",
    "fed_kg", "product_kg", "in_system_kg", "fines_kg", "mass_balance_error_kg", "mass_balance_rel",
    "drive_energy_J", "mean_power_kW", "specific_energy_kWh_t",
]
TAIL_FIGURES = ["wall_time_s", "particle_steps_per_s"]


# ----------------------------------------------------------------------------- small helpers

class StudyError(Exception):
    """study.json is missing or cannot be used; the script stops with exit status 2."""

    def __init__(self, path, what):
        super().__init__(f"{path}: {what}")
        self.path = path
        self.what = what


def shown_path(path):
    """A path as the report shows it: relative to the current folder when it lies below it (so
    a committed report does not carry the machine's absolute paths), else as it is."""
    if not isinstance(path, str) or not os.path.isabs(path):
        return path
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def warn(msg):
    """A problem with one run or one input file that the report works around."""
    print(f"study_report: warning: {msg}", file=sys.stderr)


def num(v):
    """v as a finite float, or None (missing, null, not a number, a bool, inf or nan)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def dig(d, *keys):
    """d[k1][k2]...; None as soon as a level is missing, null or not an object."""
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def to_float(s):
    """A CSV cell as a float; nan for empty or unparsable cells."""
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def stats(values):
    """n, mean, sample sd (None when n < 2), min and max of the non-None values."""
    vals = [v for v in values if v is not None]
    n = len(vals)
    if n == 0:
        return {"n": 0, "mean": None, "sd": None, "min": None, "max": None}
    mean = sum(vals) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1)) if n >= 2 else None
    return {"n": n, "mean": mean, "sd": sd, "min": min(vals), "max": max(vals)}


def fmt(v, digits=4):
    """A number for people: `digits` significant digits, '–' for None."""
    if v is None:
        return "–"
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"


def fmt_ms(s, digits=4):
    """mean ± sd of a stats() dict."""
    if s["mean"] is None:
        return "–"
    if s["sd"] is None:
        return fmt(s["mean"], digits)
    if s["sd"] <= 1e-9 * abs(s["mean"]):  # rounding noise of identical values
        return f"{fmt(s['mean'], digits)} ± 0"
    return f"{fmt(s['mean'], digits)} ± {fmt(s['sd'], 2 if digits > 2 else digits)}"


def fmt_pct(v):
    """A signed percentage with one decimal, '–' for None."""
    return "–" if v is None else f"{v:+.1f} %"


def fmt_duration(s):
    """Seconds as '5123 s (1 h 25 min)'."""
    if s is None:
        return "–"
    if s < 60:
        return f"{s:.3g} s"
    h, rem = divmod(int(round(s)), 3600)
    m = rem // 60
    return f"{s:.0f} s ({h} h {m} min)" if h else f"{s:.0f} s ({m} min {rem % 60} s)"


def rel_change(v, base):
    """100 * (v - base) / base, None when either is missing or base is 0."""
    if v is None or base is None or base == 0:
        return None
    return 100.0 * (v - base) / base


def csv_cell(v):
    """A value as written to the machine-readable CSVs: full precision, blank for None."""
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_atomic(path, data):
    """Writes text or bytes to path.part and renames it to path."""
    tmp = path + ".part"
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(tmp, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
        f.write(data)
    os.replace(tmp, path)


def write_csv(path, header, rows):
    """A CSV file written atomically; cells go through csv_cell()."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([csv_cell(c) for c in r])
    write_atomic(path, buf.getvalue())


def save_fig(fig, path):
    """A matplotlib figure saved as PNG, atomically, then closed."""
    tmp = path + ".part"
    fig.savefig(tmp, format="png", dpi=DPI)
    os.replace(tmp, path)
    plt.close(fig)


# ----------------------------------------------------------------------------- study.json

def _require_list_of_str(path, v, where):
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise StudyError(path, f"{where} should be a list of variant names")


def load_study(study_dir):
    """Reads and checks STUDY_DIR/study.json; raises StudyError naming the file on problems."""
    path = os.path.join(study_dir, "study.json")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise StudyError(path, f"cannot read it ({e.strerror or e})")
    except UnicodeDecodeError as e:
        raise StudyError(path, f"not UTF-8 text ({e.reason} at byte {e.start})")
    try:
        study = json.loads(text)
    except json.JSONDecodeError as e:
        raise StudyError(path, f"not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})")
    if not isinstance(study, dict):
        raise StudyError(path, "the top level is not a JSON object")

    runs = study.get("runs")
    if not isinstance(runs, list):
        raise StudyError(path, "'runs' is missing or not a list")
    for i, r in enumerate(runs):
        if not isinstance(r, dict):
            raise StudyError(path, f"runs[{i}] is not an object")
        if not isinstance(r.get("id"), str) or not r["id"]:
            raise StudyError(path, f"runs[{i}] has no 'id' string")
        if r.get("status") == "done" and not isinstance(r.get("dir"), str):
            raise StudyError(path, f"run {r['id']} is done but has no 'dir' string")

    variants = study.get("variants") or []
    if not isinstance(variants, list) or not all(
            isinstance(v, dict) and isinstance(v.get("name"), str) for v in variants):
        raise StudyError(path, "'variants' should be a list of objects with a 'name'")
    study["variants"] = variants

    report = study.get("report") or {}
    if not isinstance(report, dict):
        raise StudyError(path, "'report' is not an object")
    study["report"] = report
    kinds = {"psd": list, "table7": dict, "mass": dict, "compare": list, "sensitivity": dict,
             "assumptions": str}
    for key, typ in kinds.items():
        if report.get(key) is not None and not isinstance(report[key], typ):
            what = {list: "a list", dict: "an object", str: "a string"}[typ]
            raise StudyError(path, f"report.{key} should be {what}")
    for key in ("psd", "compare"):
        for i, e in enumerate(report.get(key) or []):
            if not isinstance(e, dict):
                raise StudyError(path, f"report.{key}[{i}] is not an object")
            _require_list_of_str(path, e.get("variants"), f"report.{key}[{i}].variants")
    t7 = report.get("table7")
    if t7 is not None:
        if not isinstance(t7.get("variant"), str):
            raise StudyError(path, "report.table7.variant should be a variant name")
        rows = t7.get("rows", [])
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise StudyError(path, "report.table7.rows should be a list of objects")
    mass = report.get("mass")
    if mass is not None:
        _require_list_of_str(path, mass.get("variants"), "report.mass.variants")
        iv = mass.get("interval_s", 0.5)
        if num(iv) is None or iv <= 0:
            raise StudyError(path, "report.mass.interval_s should be a number > 0")
        c = mass.get("count", 5)
        if isinstance(c, bool) or not isinstance(c, int) or c < 1:
            raise StudyError(path, "report.mass.count should be an integer >= 1")
    sens = report.get("sensitivity")
    if sens is not None:
        if not isinstance(sens.get("base"), str):
            raise StudyError(path, "report.sensitivity.base should be a variant name")
        figs = sens.get("figures", [])
        if not isinstance(figs, list) or not all(isinstance(x, str) for x in figs):
            raise StudyError(path, "report.sensitivity.figures should be a list of figure names")
        factors = sens.get("factors", [])
        if not isinstance(factors, list) or not all(
                isinstance(f, dict) and isinstance(f.get("low"), str) and isinstance(f.get("high"), str)
                for f in factors):
            raise StudyError(path, "report.sensitivity.factors should be objects with 'low' and 'high'")
    return study


# ----------------------------------------------------------------------------- one run

def read_columns(path, wanted):
    """The named columns of a CSV file as float arrays (nan for empty cells), plus the header.
    `wanted(name)` says which columns to convert; the others are skipped."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise ValueError("empty file")
        header = [h.strip() for h in header]
        idx = [(i, h) for i, h in enumerate(header) if wanted(h)]
        cols = {h: [] for _, h in idx}
        for row in reader:
            if not row:
                continue
            for i, h in idx:
                cols[h].append(to_float(row[i]) if i < len(row) else math.nan)
    return header, {h: np.array(v, dtype=float) for h, v in cols.items()}


def stabilisation_time(t, m, interval, count):
    """The stabilisation moment after the paper's section 3.3: the mass is sampled at
    t = 0, interval, 2 interval, ... up to the end of the series (linear interpolation between
    the rows); the moment is the first sample t_k whose next `count` samples are all strictly
    lower than the sample at t_k. Returns k * interval, or None when no sample qualifies."""
    ok = np.isfinite(t) & np.isfinite(m)
    t, m = t[ok], m[ok]
    if t.size < 2:
        return None
    n = int(math.floor(t[-1] / interval + 1e-9)) + 1
    if n <= count:
        return None
    k_all = np.arange(n)
    samples = np.interp(k_all * interval, t, m)
    for k in range(n - count):
        if np.all(samples[k + 1:k + 1 + count] < samples[k]):
            return k * interval
    return None


class Run:
    """One run of the study: its entry in study.json and, when done, what its folder holds."""

    def __init__(self, entry, study_dir):
        self.id = entry["id"]
        self.variant = entry.get("variant") if isinstance(entry.get("variant"), str) else self.id.split("/")[0]
        rep = entry.get("replicate")
        self.replicate = rep if isinstance(rep, int) and not isinstance(rep, bool) else None
        self.status = entry.get("status") if isinstance(entry.get("status"), str) else "unknown"
        self.seed = entry.get("seed")
        self.wall_s = num(entry.get("wall_s"))
        self.dir = os.path.join(study_dir, entry["dir"]) if isinstance(entry.get("dir"), str) else None
        self.summary = None
        self.ts = None        # {"time_s": array, "mass_system_kg": array, "power_W": array or None}
        self.psd = None       # {"sieve_m": array, "<column>": array}
        self.problem = None   # why a done run has no data
        self.figures = {}

    @property
    def usable(self):
        return self.status == "done" and self.summary is not None

    def load(self):
        """Reads summary.json (required), timeseries.csv and psd.csv (optional) of a done run."""
        if self.status != "done":
            return
        path = os.path.join(self.dir, "summary.json")
        try:
            with open(path, encoding="utf-8") as f:
                s = json.load(f)
            if not isinstance(s, dict):
                raise ValueError("not a JSON object")
            self.summary = s
        except (OSError, ValueError) as e:
            self.problem = f"{path}: {e}"
            warn(f"run {self.id}: summary.json unusable, run left out ({e})")
            return
        path = os.path.join(self.dir, "timeseries.csv")
        if os.path.exists(path):
            try:
                _, cols = read_columns(path, lambda h: h in ("time_s", "mass_system_kg") or h.endswith("_power_W"))
                if "time_s" not in cols:
                    raise ValueError("no time_s column")
                t = cols.pop("time_s")
                order = np.argsort(t, kind="stable")
                power_cols = self._power_columns(cols)
                self.ts = {
                    "time_s": t[order],
                    "mass_system_kg": cols["mass_system_kg"][order] if "mass_system_kg" in cols else None,
                    "power_W": (np.sum([cols[c] for c in power_cols], axis=0)[order] if power_cols else None),
                }
            except (OSError, ValueError, StopIteration) as e:
                warn(f"run {self.id}: {path}: {e}")
        path = os.path.join(self.dir, "psd.csv")
        if os.path.exists(path):
            try:
                _, self.psd = read_columns(path, lambda h: True)
                if "sieve_m" not in self.psd:
                    raise ValueError("no sieve_m column")
            except (OSError, ValueError) as e:
                self.psd = None
                warn(f"run {self.id}: {path}: {e}")

    def _power_columns(self, cols):
        """Names of the per-part power columns: those of the summary's parts when it lists
        them, otherwise every column ending in _power_W."""
        names = [p.get("name") for p in (self.summary.get("parts") or []) if isinstance(p, dict)]
        listed = [f"{n}_power_W" for n in names if isinstance(n, str) and f"{n}_power_W" in cols]
        return listed or [c for c in cols if c.endswith("_power_W")]

    def compute(self, interval, count):
        """Fills self.figures (name -> float or None) from the summary and the time series."""
        s = self.summary
        f = {}

        def mm(*keys):
            v = num(dig(s, *keys))
            return None if v is None else 1e3 * v

        f["d50_mm"] = mm("product", "d50_m")
        f["d80_mm"] = mm("product", "d80_m")
        f["feed_d50_mm"] = mm("feed", "d50_m")
        f["feed_d80_mm"] = mm("feed", "d80_m")
        f["degree50"] = num(dig(s, "fragmentation_degree", "D50/d50"))
        f["degree80"] = num(dig(s, "fragmentation_degree", "D80/d80"))
        # Without fragmentation_degree, the degree follows from the feed and product sizes.
        for deg, feed, prod in (("degree50", "feed_d50_mm", "d50_mm"), ("degree80", "feed_d80_mm", "d80_mm")):
            if f[deg] is None and f[feed] is not None and f[prod]:
                f[deg] = f[feed] / f[prod]

        # Stabilisation and mass held, from the time series.
        stab = held = None
        t = self.ts["time_s"] if self.ts else None
        m = self.ts["mass_system_kg"] if self.ts else None
        if t is not None and m is not None:
            stab = stabilisation_time(t, m, interval, count)
            ok = np.isfinite(t) & np.isfinite(m)
            tt, mm_ = t[ok], m[ok]
            if tt.size:
                if stab is not None:
                    sel = tt >= stab - 1e-9 * interval
                else:
                    sel = tt >= tt[0] + (tt[-1] - tt[0]) * 2.0 / 3.0
                if np.any(sel):
                    held = float(np.mean(mm_[sel]))
        f["stabilisation_time_s"] = stab
        f["stabilisation_time_summary_s"] = num(s.get("stabilisation_time_s"))
        f["mass_held_kg"] = held

        # Mass balance. Fines (below the resolved size) count as product.
        mb = s.get("mass_balance_kg") if isinstance(s.get("mass_balance_kg"), dict) else {}
        fed, sinks, fines = num(mb.get("fed")), num(mb.get("through_sinks")), num(mb.get("fines"))
        initial, err = num(mb.get("initial")), num(mb.get("error"))
        f["fed_kg"] = fed
        f["product_kg"] = None if sinks is None else sinks + (fines or 0.0)
        f["in_system_kg"] = num(mb.get("in_system"))
        f["fines_kg"] = fines
        f["mass_balance_error_kg"] = err
        total_in = (initial or 0.0) + (fed or 0.0)
        f["mass_balance_rel"] = abs(err) / total_in if err is not None and total_in > 0 else None

        # Drive energy, power and specific energy.
        parts = [p for p in (s.get("parts") or []) if isinstance(p, dict)]
        drives = [num(p.get("drive_energy_J")) for p in parts]
        drives = [d for d in drives if d is not None]
        drive = sum(drives) if drives else None
        time_s = num(s.get("time_s"))
        if time_s is None and t is not None and t.size:
            time_s = float(t[-1])
        f["drive_energy_J"] = drive
        f["mean_power_kW"] = drive / time_s / 1000.0 if drive is not None and time_s else None
        prod = f["product_kg"]
        f["specific_energy_kWh_t"] = drive / 3.6e6 / (prod / 1000.0) if drive is not None and prod else None

        # Wear of each part with a wear volume; the mean over the hinged hammers.
        hammer_wear = []
        for p in parts:
            w = num(p.get("wear_volume_m3"))
            name = p.get("name")
            if w is None or not isinstance(name, str):
                continue
            f[f"wear_{name}_mm3"] = w * 1e9
            if p.get("kind") == "hinged":
                hammer_wear.append(w * 1e9)
        f["wear_hammers_mean_mm3"] = sum(hammer_wear) / len(hammer_wear) if hammer_wear else None

        # Breakage.
        f["breakage_events"] = num(dig(s, "breakage", "breakage_events"))
        f["damage_events"] = num(dig(s, "breakage", "damage_events"))
        gens = dig(s, "breakage", "by_generation")
        if isinstance(gens, list):
            for g in gens:
                k = g.get("generation") if isinstance(g, dict) else None
                if isinstance(k, int) and not isinstance(k, bool):
                    f[f"events_gen{k}"] = num(g.get("events"))

        f["wall_time_s"] = num(s.get("wall_time_s"))
        if f["wall_time_s"] is None:
            f["wall_time_s"] = self.wall_s
        f["particle_steps_per_s"] = num(s.get("particle_steps_per_s"))
        self.figures = f


# ----------------------------------------------------------------------------- curves

def psd_curve(psd, column):
    """(sizes in m ascending, passing fraction) of one psd.csv column; None with < 2 points."""
    if psd is None or column not in psd:
        return None
    s, p = psd["sieve_m"], psd[column]
    ok = np.isfinite(s) & np.isfinite(p) & (s > 0)
    s, p = s[ok], p[ok]
    if s.size < 2:
        return None
    order = np.argsort(s, kind="stable")
    return s[order], p[order]


def mean_psd(curves, points=200):
    """Replicate mean, min and max of cumulative curves sampled on a common log-size grid.
    Each curve is interpolated linearly in log(size); the grid spans the sizes that every
    curve covers (no extrapolation). Returns (grid_m, mean, lo, hi) or None."""
    lo = max(c[0][0] for c in curves)
    hi = min(c[0][-1] for c in curves)
    if not hi > lo:
        return None
    grid = np.geomspace(lo, hi, points)
    vals = np.array([np.interp(np.log(grid), np.log(s), p) for s, p in curves])
    return grid, vals.mean(axis=0), vals.min(axis=0), vals.max(axis=0)


def mean_series(series):
    """Mean of several time series (t, y) on a common time axis: the sample times of the
    longest series inside the interval all of them cover, the others interpolated linearly.
    Returns (t, mean) or None."""
    clean = []
    for t, y in series:
        ok = np.isfinite(t) & np.isfinite(y)
        if np.count_nonzero(ok) >= 2:
            clean.append((t[ok], y[ok]))
    if not clean:
        return None
    t0 = max(t[0] for t, _ in clean)
    t1 = min(t[-1] for t, _ in clean)
    longest = max(clean, key=lambda c: c[0].size)[0]
    tol = 1e-9 * max(abs(t1), 1.0)
    grid = longest[(longest >= t0 - tol) & (longest <= t1 + tol)]
    if grid.size < 2:
        return None
    return grid, np.mean([np.interp(grid, t, y) for t, y in clean], axis=0)


# ----------------------------------------------------------------------------- report blocks

class Doc:
    """The report as a list of blocks, rendered once to Markdown and once to HTML.
    Blocks: ("h", level, text), ("p", text), ("list", items), ("table", header, rows),
    ("img", file, caption), ("md", markdown text included as given)."""

    def __init__(self):
        self.blocks = []

    def h(self, level, text):
        self.blocks.append(("h", level, text))

    def p(self, text):
        self.blocks.append(("p", text))

    def items(self, items):
        if items:
            self.blocks.append(("list", list(items)))

    def table(self, header, rows):
        self.blocks.append(("table", list(header), [list(r) for r in rows]))

    def img(self, file, caption):
        self.blocks.append(("img", file, caption))

    def md(self, text):
        self.blocks.append(("md", text))

    # Markdown ---------------------------------------------------------------
    def markdown(self):
        out = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2])
            elif kind == "p":
                out.append(b[1])
            elif kind == "list":
                out.append("\n".join(f"- {x}" for x in b[1]))
            elif kind == "table":
                def row(cells):
                    return "| " + " | ".join(str(c).replace("|", "\\|").replace("\n", " ") for c in cells) + " |"
                lines = [row(b[1]), "|" + "|".join(["---"] + ["---:"] * (len(b[1]) - 1)) + "|"]
                lines += [row(r) for r in b[2]]
                out.append("\n".join(lines))
            elif kind == "img":
                out.append(f"![{b[2]}]({b[1]})")
            elif kind == "md":
                out.append(b[1].strip())
        return "\n\n".join(out) + "\n"

    # HTML -------------------------------------------------------------------
    def html(self, title, image_dir):
        e = html.escape
        body = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                body.append(f"<h{b[1]}>{e(b[2])}</h{b[1]}>")
            elif kind == "p":
                body.append(f"<p>{e(b[1])}</p>")
            elif kind == "list":
                body.append("<ul>" + "".join(f"<li>{e(str(x))}</li>" for x in b[1]) + "</ul>")
            elif kind == "table":
                head = "".join(f"<th>{e(str(c))}</th>" for c in b[1])
                rows = "".join("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>" for r in b[2])
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
            elif kind == "img":
                try:
                    with open(os.path.join(image_dir, b[1]), "rb") as f:
                        data = base64.b64encode(f.read()).decode("ascii")
                    body.append(f'<figure><img alt="{e(b[2])}" src="data:image/png;base64,{data}">'
                                f"<figcaption>{e(b[2])}</figcaption></figure>")
                except OSError:
                    body.append(f"<p>(image {e(b[1])} missing)</p>")
            elif kind == "md":
                body.append(markdown_to_html(b[1]))
        css = ("body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}"
               "table{border-collapse:collapse;margin:.5em 0 1em}"
               "th,td{border:1px solid #bbb;padding:2px 8px;text-align:right}"
               "th:first-child,td:first-child{text-align:left}th{background:#eee}"
               "img{max-width:100%}figure{margin:1em 0}figcaption{font-size:90%;color:#555}"
               "pre{background:#f5f5f5;padding:.5em;overflow-x:auto}")
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                f"<title>{e(title)}</title><style>{css}</style></head><body>\n"
                + "\n".join(body) + "\n</body></html>\n")


def markdown_to_html(text):
    """A small Markdown subset as HTML, for the assumptions file: headings, bullet lists,
    fenced code, paragraphs; tables and anything else are kept as preformatted text."""
    e = html.escape
    out, para, items, pre, fence = [], [], [], [], None

    def flush():
        if para:
            out.append("<p>" + e(" ".join(para)) + "</p>")
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{e(x)}</li>" for x in items) + "</ul>")
            items.clear()
        if pre:
            out.append("<pre>" + e("\n".join(pre)) + "</pre>")
            pre.clear()

    for line in text.splitlines():
        s = line.strip()
        if fence is not None:
            if s.startswith("```"):
                out.append("<pre>" + e("\n".join(fence)) + "</pre>")
                fence = None
            else:
                fence.append(line)
            continue
        if s.startswith("```"):
            flush()
            fence = []
        elif not s:
            flush()
        elif s.startswith("#"):
            flush()
            level = min(len(s) - len(s.lstrip("#")) + 2, 6)  # below the report's own headings
            out.append(f"<h{level}>{e(s.lstrip('#').strip())}</h{level}>")
        elif s[:2] in ("- ", "* "):
            if para or pre:
                flush()
            items.append(s[2:])
        elif s.startswith("|"):
            if para or items:
                flush()
            pre.append(line)
        else:
            if items or pre:
                flush()
            para.append(s)
    if fence is not None:
        out.append("<pre>" + e("\n".join(fence)) + "</pre>")
    flush()
    return "\n".join(out)


# ----------------------------------------------------------------------------- the study

class Study:
    """A study folder: its runs, their figures, and the report made from them."""

    def __init__(self, study_dir, study):
        self.dir = study_dir
        self.study = study
        self.report = study["report"]
        self.out = os.path.join(study_dir, "report")
        mass = self.report.get("mass") or {}
        self.interval = float(mass.get("interval_s", 0.5))
        self.count = int(mass.get("count", 5))
        self.runs = [Run(e, study_dir) for e in study["runs"]]
        for r in self.runs:
            r.load()
            if r.usable:
                r.compute(self.interval, self.count)
        self.labels = {v["name"]: v.get("label") for v in study["variants"]}
        names = [v["name"] for v in study["variants"]]
        names += [r.variant for r in self.runs if r.variant not in names]
        self.variant_names = list(dict.fromkeys(names))
        self.done = {v: sorted((r for r in self.runs if r.usable and r.variant == v),
                               key=lambda r: (r.replicate is None, r.replicate or 0, r.id))
                     for v in self.variant_names}
        cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        self.colour = {v: cycle[i % len(cycle)] for i, v in enumerate(self.variant_names)}
        self.notes = []  # problems with optional inputs, shown in the report
        self.doc = Doc()

    # --- access ---------------------------------------------------------------
    def label(self, v):
        lab = self.labels.get(v)
        return f"{v} ({lab})" if lab else v

    def stat(self, variant, figure):
        return stats([r.figures.get(figure) for r in self.done.get(variant, [])])

    def mean(self, variant, figure):
        return self.stat(variant, figure)["mean"]

    def usable_runs(self):
        return [r for r in self.runs if r.usable]

    def figure_names(self):
        """Every figure of every run: the fixed ones, then per-part wear, hammer mean,
        breakage counts, events per generation, then performance."""
        seen = set()
        for r in self.usable_runs():
            seen.update(r.figures)
        wear = []
        for r in self.usable_runs():
            for k in r.figures:
                if k.startswith("wear_") and k != "wear_hammers_mean_mm3" and k not in wear:
                    wear.append(k)
        gens = sorted((k for k in seen if k.startswith("events_gen")), key=lambda k: int(k[len("events_gen"):]))
        return FIXED_FIGURES + wear + ["wear_hammers_mean_mm3", "breakage_events", "damage_events"] + gens + TAIL_FIGURES

    def path(self, name):
        return os.path.join(self.out, name)

    # --- the whole report -------------------------------------------------------
    def make(self):
        os.makedirs(self.out, exist_ok=True)
        plt.rcParams.update({"font.size": 10, "axes.titlesize": 11, "legend.fontsize": 8})
        self.write_figures_csv()
        self.write_summary_csv()
        s = self.study
        title = s.get("title") or s.get("name") or "rubble study"
        d = self.doc
        d.h(1, title)
        done = self.usable_runs()
        d.items([f"study: {s.get('name', '–')}" + (f" ({shown_path(s['file'])})" if s.get("file") else ""),
                 f"profile: {s.get('profile', '–')}, cores: {s.get('cores', '–')}",
                 f"wall time of the study: {fmt_duration(num(s.get('wall_time_s')))}",
                 f"runs: {len(self.runs)}, done with data: {len(done)}"])
        self.section_runs()
        if self.report.get("assumptions"):
            self.section_assumptions()
        if self.report.get("table7") is not None:
            self.section_table7()
        if self.report.get("psd"):
            self.section_psd()
        self.section_sizes()
        if self.report.get("mass") is not None:
            self.section_mass()
        for entry in self.report.get("compare") or []:
            self.section_compare(entry)
        if self.report.get("sensitivity") is not None:
            self.section_sensitivity()
        self.section_power()
        self.section_wear()
        self.section_breakage()
        self.section_mass_balance()
        if self.notes:
            d.h(2, "Notes")
            d.items(self.notes)
        write_atomic(self.path("report.md"), d.markdown())
        write_atomic(self.path("report.html"), d.html(title, self.out))

    # --- CSV files ----------------------------------------------------------------
    def write_figures_csv(self):
        names = self.figure_names()
        rows = [[r.id, r.variant, r.replicate, f, r.figures.get(f)] for r in self.usable_runs() for f in names]
        write_csv(self.path("figures.csv"), ["run", "variant", "replicate", "figure", "value"], rows)

    def write_summary_csv(self):
        rows = []
        for v in self.variant_names:
            for f in self.figure_names():
                st = self.stat(v, f)
                rows.append([v, f, st["n"], st["mean"], st["sd"], st["min"], st["max"]])
        write_csv(self.path("summary.csv"), ["variant", "figure", "n", "mean", "sd", "min", "max"], rows)

    # --- sections -----------------------------------------------------------------
    def section_runs(self):
        d = self.doc
        d.h(2, "Runs")
        d.table(["run", "variant", "replicate", "seed", "status", "wall time (s)"],
                [[r.id, r.variant, r.replicate if r.replicate is not None else "–",
                  r.seed if r.seed is not None else "–",
                  r.status if r.usable or r.status != "done" else "done (no data)",
                  fmt(r.wall_s if r.wall_s is not None else r.figures.get("wall_time_s"))] for r in self.runs])
        missing = [r for r in self.runs if not r.usable]
        if missing:
            d.h(3, "Missing or failed runs")
            d.items(f"{r.id}: {r.status}" + (f" ({r.problem})" if r.problem else "") for r in missing)

    def section_assumptions(self):
        name = self.report["assumptions"]
        cands = [name] if os.path.isabs(name) else [os.path.join(self.dir, name)]
        f = self.study.get("file")
        if not os.path.isabs(name) and isinstance(f, str):
            cands.append(os.path.join(os.path.dirname(f), name))
        for c in cands:
            try:
                with open(c, encoding="utf-8") as fh:
                    text = fh.read()
            except OSError:
                continue
            self.doc.h(2, f"Assumptions ({shown_path(name)})")
            # Shift the file's headings below the report's own section headings.
            lines = [("##" + ln) if ln.startswith("#") else ln for ln in text.splitlines()]
            self.doc.md("\n".join(lines))
            return
        self.notes.append(f"assumptions file {name} not found (looked in: {', '.join(cands)})")

    def section_table7(self):
        t7 = self.report["table7"]
        v = t7["variant"]
        cols = ["d50_mm", "d80_mm", "degree50", "degree80"]
        ref_rows = [r for r in t7.get("rows", [])]
        st = {c: self.stat(v, c) for c in cols}
        rows = [[r.get("source", "")] + [r.get(c) for c in cols] for r in ref_rows]
        rows.append(["rubble"] + [st[c]["mean"] for c in cols])
        rows.append(["rubble_sd"] + [st[c]["sd"] for c in cols])
        write_csv(self.path("table7.csv"), ["source"] + cols, rows)

        d = self.doc
        d.h(2, "Table 7: product sizes and fragmentation degree")
        n = st["d50_mm"]["n"]
        d.p(f"rubble: mean ± sample sd over {n} done replicate(s) of variant {self.label(v)}. "
            "Degree of fragmentation = feed size / product size.")
        table = [[r.get("source", "")] + [fmt(num(r.get(c))) for c in cols] for r in ref_rows]
        table.append([f"rubble (n = {n})"] + [fmt_ms(st[c]) for c in cols])
        for r in ref_rows:
            table.append([f"rubble vs {r.get('source', '')} (%)"]
                         + [fmt_pct(rel_change(st[c]["mean"], num(r.get(c)))) for c in cols])
        d.table(["source", "d50 (mm)", "d80 (mm)", "D50/d50", "D80/d80"], table)
        feed = t7.get("feed") if isinstance(t7.get("feed"), dict) else None
        if feed:
            d.p(f"Feed: paper d50 = {fmt(num(feed.get('d50_mm')))} mm, d80 = {fmt(num(feed.get('d80_mm')))} mm; "
                f"rubble d50 = {fmt_ms(self.stat(v, 'feed_d50_mm'))} mm, d80 = {fmt_ms(self.stat(v, 'feed_d80_mm'))} mm.")

    def read_reference_curve(self, ref):
        """(size_m, passing) of a reference curve file, or None with a note."""
        f = ref.get("file") if isinstance(ref, dict) else None
        if not isinstance(f, str):
            self.notes.append("a reference curve has no 'file'")
            return None
        path = f if os.path.isabs(f) else os.path.join(self.dir, f)
        try:
            _, cols = read_columns(path, lambda h: h in ("size_m", "passing"))
            c = psd_curve({"sieve_m": cols["size_m"], "passing": cols["passing"]}, "passing")
            if c is None:
                raise ValueError("fewer than 2 points")
            return c
        except (OSError, ValueError, KeyError) as e:
            self.notes.append(f"reference curve {path} not drawn: {e}")
            return None

    def section_psd(self):
        d = self.doc
        d.h(2, "Size distributions")
        d.p("Product: replicate mean of the cumulative passing, each replicate interpolated in "
            "log(size) onto a common grid over the sizes every replicate covers; the band is the "
            "min–max over the replicates. Feed dashed, reference curves in black.")
        markers = ["o", "s", "^", "D", "v", "P", "X"]
        for k, entry in enumerate(self.report["psd"], start=1):
            fig, ax = plt.subplots(figsize=(8, 5))
            drew = False
            for v in entry["variants"]:
                c = self.colour.get(v, "C0")
                runs = self.done.get(v, [])
                curves = [x for x in (psd_curve(r.psd, "product_passing") for r in runs) if x]
                m = mean_psd(curves) if curves else None
                if m:
                    g, mean, lo, hi = m
                    ax.plot(1e3 * g, 100 * mean, color=c, lw=1.8, label=f"{self.label(v)}: product (n = {len(curves)})")
                    if len(curves) > 1:
                        ax.fill_between(1e3 * g, 100 * lo, 100 * hi, color=c, alpha=0.2, lw=0)
                    drew = True
                if entry.get("feed"):
                    feeds = [x for x in (psd_curve(r.psd, "feed_passing") for r in runs) if x]
                    mf = mean_psd(feeds) if feeds else None
                    if mf:
                        ax.plot(1e3 * mf[0], 100 * mf[1], "--", color=c, lw=1.2, label=f"{v}: feed")
                        drew = True
            for i, ref in enumerate(entry.get("reference_curves") or []):
                curve = self.read_reference_curve(ref)
                if curve:
                    ax.plot(1e3 * curve[0], 100 * curve[1], color="k", marker=markers[i % len(markers)],
                            ls=":", lw=0.8, ms=5, label=ref.get("label", "reference"))
                    drew = True
            for y in (50, 80):
                ax.axhline(y, color="0.6", lw=0.8, ls="-", zorder=0)
            if drew:
                ax.set_xscale("log")
            ax.set_xlabel("size (mm)")
            ax.set_ylabel("cumulative passing (%)")
            ax.set_ylim(0, 102)
            ax.grid(True, which="both", alpha=0.3)
            title = entry.get("title") or f"Size distributions {k}"
            ax.set_title(title)
            if drew:
                ax.legend(loc="best")
            fig.tight_layout()
            name = f"psd_{k}.png"
            save_fig(fig, self.path(name))
            d.h(3, title)
            d.img(name, title)

    def section_sizes(self):
        d = self.doc
        d.h(2, "Product sizes per variant")
        d.p("Mean ± sample sd over the done replicates; n is the number of replicates with a value.")
        figs = ["d50_mm", "d80_mm", "degree50", "degree80", "feed_d50_mm", "feed_d80_mm"]
        rows = []
        for v in self.variant_names:
            st = [self.stat(v, f) for f in figs]
            rows.append([self.label(v), st[0]["n"]] + [fmt_ms(s) for s in st])
        d.table(["variant", "n", "d50 (mm)", "d80 (mm)", "D50/d50", "D80/d80", "feed d50 (mm)", "feed d80 (mm)"], rows)

    def _series(self, v, key):
        return [(r.ts["time_s"], r.ts[key]) for r in self.done.get(v, []) if r.ts and r.ts.get(key) is not None]

    def section_mass(self):
        mass = self.report["mass"]
        variants = mass["variants"]
        ref = mass.get("reference") if isinstance(mass.get("reference"), str) else (variants[0] if variants else None)
        d = self.doc
        d.h(2, "Mass inside the crusher")
        d.p(f"Stabilisation after §3.3 of the paper: the mass is sampled every {fmt(self.interval)} s "
            f"(linear interpolation between the recorded rows); the stabilisation moment is the first sample "
            f"followed by {self.count} lower ones. Mass held: mean of the recorded mass from the stabilisation "
            "moment to the end (the last third of the run where no moment is found).")

        # Figure 17: mass against time.
        fig, ax = plt.subplots(figsize=(8, 5))
        for v in variants:
            c = self.colour.get(v, "C0")
            series = self._series(v, "mass_system_kg")
            for t, m in series:
                ax.plot(t, m, color=c, lw=0.6, alpha=0.45)
            mean = mean_series(series)
            st = self.mean(v, "stabilisation_time_s")
            if mean:
                lab = self.label(v) + (f", stabilised at {st:.3g} s" if st is not None else "")
                ax.plot(mean[0], mean[1], color=c, lw=1.8, label=lab)
            if st is not None:
                ax.axvline(st, color=c, ls="--", lw=1.0)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("mass inside the crusher (kg)")
        ax.set_title("Mass inside the crusher (cf. Figure 17)")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best")
        fig.tight_layout()
        save_fig(fig, self.path("mass.png"))
        d.img("mass.png", "Mass inside the crusher against time; thin lines: replicates, thick: mean, dashed: mean stabilisation time")

        # Figure 18: relative mass.
        ref_held = self.mean(ref, "mass_held_kg") if ref else None
        fig, ax = plt.subplots(figsize=(8, 5))
        if ref_held:
            for v in variants:
                mean = mean_series(self._series(v, "mass_system_kg"))
                if mean:
                    ax.plot(mean[0], 100.0 * mean[1] / ref_held, color=self.colour.get(v, "C0"), lw=1.5, label=self.label(v))
        else:
            self.notes.append(f"relative mass not drawn: no mass held for the reference variant {ref}")
        ax.axhline(100, color="k", lw=0.8)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"mass inside the crusher (% of {ref}'s mass held)")
        ax.set_title("Relative mass inside the crusher (cf. Figure 18)")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best")
        fig.tight_layout()
        save_fig(fig, self.path("relative_mass.png"))
        d.img("relative_mass.png", f"Replicate-mean mass as a percentage of the mean mass held by {ref}")

        rows, csv_rows = [], []
        for v in variants:
            st = self.stat(v, "stabilisation_time_s")
            ss = self.stat(v, "stabilisation_time_summary_s")
            held = self.stat(v, "mass_held_kg")
            rel = 100.0 * held["mean"] / ref_held if held["mean"] is not None and ref_held else None
            rows.append([self.label(v), held["n"], fmt_ms(st), fmt_ms(ss), fmt_ms(held), fmt(rel)])
            csv_rows.append([v, held["n"], st["n"], st["mean"], st["sd"], ss["mean"], held["mean"], held["sd"], rel])
        d.table(["variant", "n", "stabilisation (s)", "stabilisation in summary (s)", "mass held (kg)",
                 f"relative to {ref} (%)"], rows)
        write_csv(self.path("mass.csv"),
                  ["variant", "n", "n_stabilised", "stabilisation_time_s", "stabilisation_time_sd_s",
                   "stabilisation_time_summary_s", "mass_held_kg", "mass_held_sd_kg", "relative_mass_pct"], csv_rows)

        if mass.get("finding"):
            d.p(str(mass["finding"]))
        st_ref = self.mean(ref, "stabilisation_time_s") if ref else None
        for v in variants:
            if v == ref:
                continue
            st_v = self.mean(v, "stabilisation_time_s")
            if st_v is None or st_ref is None:
                part1 = (f"the stabilisation time could not be determined for "
                         f"{' and '.join(x for x, s in ((v, st_v), (ref, st_ref)) if s is None)}")
            else:
                word = "longer" if st_v > st_ref else "shorter" if st_v < st_ref else "as long"
                part1 = (f"stabilisation took {word} with {v} than with {ref}" if word != "as long"
                         else f"stabilisation took as long with {v} as with {ref}")
                part1 += f" ({fmt(st_v, 3)} s against {fmt(st_ref, 3)} s)"
            held_v = self.mean(v, "mass_held_kg")
            rel = rel_change(held_v, ref_held)
            part2 = ("the mass held could not be compared" if rel is None else
                     f"the mass held after it was {fmt_pct(rel)} relative to {ref} "
                     f"({fmt(held_v)} kg against {fmt(ref_held)} kg)")
            d.p(f"rubble: {part1}, and {part2}.")

    def section_compare(self, entry):
        d = self.doc
        title = entry.get("title") or "Comparison"
        d.h(2, title)
        if entry.get("note"):
            d.p(str(entry["note"]))
        figs = [("d50_mm", "d50 (mm)"), ("d80_mm", "d80 (mm)"), ("mass_held_kg", "mass held (kg)")]
        vs = entry["variants"]
        rows = [[self.label(v), self.stat(v, "d50_mm")["n"]] + [fmt_ms(self.stat(v, f)) for f, _ in figs] for v in vs]
        for v in vs[1:]:
            rows.append([f"{v} vs {vs[0]} (%)", ""]
                        + [fmt_pct(rel_change(self.mean(v, f), self.mean(vs[0], f))) for f, _ in figs])
        d.table(["variant", "n"] + [lab for _, lab in figs], rows)

    def section_sensitivity(self):
        sens = self.report["sensitivity"]
        base = sens["base"]
        figs = sens.get("figures") or ["d50_mm", "d80_mm", "mass_held_kg"]
        factors = sens.get("factors") or []
        d = self.doc
        d.h(2, "Sensitivity")
        d.p(f"Change of each figure at each factor's low and high variant, in % of the mean of the base variant {base}.")
        rows, csv_rows, effects = [], [], {}
        for fg in figs:
            b = self.mean(base, fg)
            effects[fg] = []
            for fac in factors:
                lab = fac.get("label") or f"{fac['low']} / {fac['high']}"
                lo, hi = self.mean(fac["low"], fg), self.mean(fac["high"], fg)
                plo, phi = rel_change(lo, b), rel_change(hi, b)
                rows.append([lab, fg, fmt(b), fmt(lo), fmt(hi), fmt_pct(plo), fmt_pct(phi)])
                csv_rows.append([lab, fg, b, lo, hi, plo, phi])
                if plo is not None or phi is not None:
                    effects[fg].append((lab, plo, phi))
        write_csv(self.path("sensitivity.csv"),
                  ["factor", "figure", "base", "low", "high", "low_change_pct", "high_change_pct"], csv_rows)

        nf = max(len(factors), 1)
        fig, axes = plt.subplots(len(figs), 1, figsize=(8, max(2.0, 0.5 * nf + 1.2) * len(figs)), squeeze=False)
        for ax, fg in zip(axes[:, 0], figs):
            eff = sorted(effects[fg], key=lambda e: max(abs(e[1] or 0), abs(e[2] or 0)))  # largest on top
            y = np.arange(len(eff))
            ax.barh(y - 0.2, [e[1] or 0 for e in eff], height=0.4, color="tab:blue", label="low")
            ax.barh(y + 0.2, [e[2] or 0 for e in eff], height=0.4, color="tab:red", label="high")
            ax.set_yticks(y)
            ax.set_yticklabels([e[0] for e in eff])
            ax.set_ylim(-0.7, max(len(eff), 1) - 0.3)
            ax.axvline(0, color="k", lw=0.8)
            ax.set_xlabel(f"change of {fg} (% of {base})")
            ax.grid(True, axis="x", alpha=0.3)
            if not eff:
                ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center")
            else:
                ax.legend(loc="best")
        axes[0, 0].set_title(f"Sensitivity around {base}")
        fig.tight_layout()
        save_fig(fig, self.path("tornado.png"))
        d.img("tornado.png", "Sensitivity: change at each factor's low and high level")
        d.table(["factor", "figure", "base", "low", "high", "low change", "high change"], rows)

    def section_power(self):
        d = self.doc
        d.h(2, "Drive power and specific energy")
        mass = self.report.get("mass")
        variants = mass["variants"] if mass else self.variant_names
        fig, ax = plt.subplots(figsize=(8, 5))
        drew = False
        for v in variants:
            mean = mean_series(self._series(v, "power_W"))
            if mean:
                ax.plot(mean[0], mean[1] / 1e3, color=self.colour.get(v, "C0"), lw=1.3, label=self.label(v))
                drew = True
        ax.set_xlabel("time (s)")
        ax.set_ylabel("total drive power (kW)")
        ax.set_title("Drive power, sum over the parts (replicate mean)")
        ax.grid(True, alpha=0.3)
        if drew:
            ax.legend(loc="best")
        else:
            ax.text(0.5, 0.5, "no power columns in the time series", transform=ax.transAxes, ha="center")
        fig.tight_layout()
        save_fig(fig, self.path("power.png"))
        d.img("power.png", "Total drive power against time")
        d.p("Specific energy = drive energy (kWh) / product (t); product = mass through the sinks plus fines.")
        d.table(["variant", "n", "drive energy (kJ)", "mean power (kW)", "product (kg)", "specific energy (kWh/t)"],
                [[self.label(v), self.stat(v, "drive_energy_J")["n"],
                  fmt_ms(stats([None if x is None else x / 1e3 for x in
                                (r.figures.get("drive_energy_J") for r in self.done[v])])),
                  fmt_ms(self.stat(v, "mean_power_kW")), fmt_ms(self.stat(v, "product_kg")),
                  fmt_ms(self.stat(v, "specific_energy_kWh_t"))] for v in self.variant_names])

    def section_wear(self):
        runs = self.usable_runs()
        if not any(k.startswith("wear_") and r.figures[k] is not None for r in runs for k in r.figures):
            return
        d = self.doc
        d.h(2, "Wear")
        d.table(["variant", "n", "mean wear per hammer (mm³)"],
                [[self.label(v), self.stat(v, "wear_hammers_mean_mm3")["n"], fmt_ms(self.stat(v, "wear_hammers_mean_mm3"))]
                 for v in self.variant_names])
        rows = []
        for v in self.variant_names:
            if not self.done[v]:
                continue
            r = self.done[v][0]
            for p in r.summary.get("parts") or []:
                if not isinstance(p, dict) or num(p.get("wear_volume_m3")) is None:
                    continue
                depth = num(p.get("max_wear_depth_m"))
                rows.append([v, r.id, p.get("name", "–"), p.get("kind", "–"), fmt(num(p["wear_volume_m3"]) * 1e9),
                             fmt(None if depth is None else depth * 1e6)])
        d.p("Per part, first replicate of each variant:")
        d.table(["variant", "run", "part", "kind", "wear volume (mm³)", "max wear depth (µm)"], rows)

    def section_breakage(self):
        gens = sorted({int(k[len("events_gen"):]) for r in self.usable_runs() for k in r.figures
                       if k.startswith("events_gen")})
        if not gens:
            return
        d = self.doc
        d.h(2, "Breakage events by generation")
        # Mean per variant over the runs that list generations; a generation a run does not
        # list had no events in it.
        means = {}
        for v in self.variant_names:
            rs = [r for r in self.done[v] if any(k.startswith("events_gen") for k in r.figures)]
            if rs:
                means[v] = [sum(r.figures.get(f"events_gen{g}") or 0.0 for r in rs) / len(rs) for g in gens]
        fig, ax = plt.subplots(figsize=(8, 5))
        width = 0.8 / max(len(means), 1)
        for i, (v, vals) in enumerate(means.items()):
            ax.bar(np.arange(len(gens)) + (i - (len(means) - 1) / 2) * width, vals, width=width,
                   color=self.colour.get(v, "C0"), label=self.label(v))
        ax.set_xticks(np.arange(len(gens)))
        ax.set_xticklabels([str(g) for g in gens])
        ax.set_xlabel("generation of the breaking particle (0 = feed)")
        ax.set_ylabel("breakage events per run (replicate mean)")
        ax.set_title("Breakage events by generation")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="best")
        fig.tight_layout()
        save_fig(fig, self.path("breakage_generations.png"))
        d.img("breakage_generations.png", "Breakage events by generation")
        d.table(["variant", "breakage events", "damage events"] + [f"gen {g}" for g in gens],
                [[self.label(v), fmt_ms(self.stat(v, "breakage_events")), fmt_ms(self.stat(v, "damage_events"))]
                 + [fmt(x) for x in vals] for v, vals in means.items()])

    def section_mass_balance(self):
        d = self.doc
        d.h(2, "Mass balance")
        runs = self.usable_runs()
        d.table(["run", "fed (kg)", "product (kg)", "in system (kg)", "fines (kg)", "error (kg)", "relative error"],
                [[r.id] + [fmt(r.figures.get(f)) for f in ("fed_kg", "product_kg", "in_system_kg", "fines_kg",
                                                             "mass_balance_error_kg", "mass_balance_rel")]
                 for r in runs])
        bad = [r.id for r in runs if r.figures.get("mass_balance_rel") is None or r.figures["mass_balance_rel"] > 1e-9]
        if not runs:
            d.p("No done runs.")
        elif not bad:
            d.p(f"All {len(runs)} done runs close the mass balance within 1e-9 relative.")
        else:
            d.p(f"Not all runs close the mass balance within 1e-9 relative: {', '.join(bad)} "
                "(above the limit or without a balance).")


def main(argv):
    if len(argv) == 2 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if len(argv) != 2:
        print("usage: study_report.py STUDY_DIR", file=sys.stderr)
        return 2
    try:
        study = load_study(argv[1])
    except StudyError as e:
        print(f"study_report: {e.path}: {e.what}", file=sys.stderr)
        return 2
    Study(argv[1], study).make()
    print(f"study_report: wrote {os.path.join(argv[1], 'report')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
