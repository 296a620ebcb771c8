#!/usr/bin/python3
"""Test of scripts/study_report.py on a synthetic study built in a temporary folder.

The study has two variants, "reference" (3 replicates) and "single-sided" (2 replicates),
and one more run with status "failed". Their summary.json, timeseries.csv and psd.csv are
made here from simple formulas, so the figures the report should give are known and are
computed again here by hand. The script is run as a subprocess with /usr/bin/python3.

Plain Python, no pytest: prints each failure, then "N passed, M failed"; exit status 0 only
when nothing failed.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.normpath(os.path.join(HERE, "..", "..", "scripts", "study_report.py"))
PYTHON = "/usr/bin/python3"

PASSED = 0
FAILED = []


def check(ok, what):
    """Counts one check; remembers and prints a failing one."""
    global PASSED
    if ok:
        PASSED += 1
    else:
        FAILED.append(what)
        print(f"FAIL: {what}")


def close(a, b, rel):
    """a and b agree to `rel` relative (both None counts as agreement)."""
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def mean(xs):
    return sum(xs) / len(xs)


def sample_sd(xs):
    m = mean(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))


# ----------------------------------------------------------------------------- the synthetic study

TIMES = [i / 10 for i in range(71)]  # 0 .. 7 s every 0.1 s, written as "0.1", "1.5", ...
PARTS = [("rotor", "moving"), ("hammers_a.1", "hinged"), ("hammers_a.2", "hinged"), ("grate", "fixed")]


def piecewise(points, t):
    """The polyline through points [(t, m), ...] at time t."""
    for (t0, m0), (t1, m1) in zip(points, points[1:]):
        if t <= t1:
            return m0 + (m1 - m0) * (t - t0) / (t1 - t0)
    return points[-1][1]


# Reference: a first local maximum of 40 kg at 1.0 s is followed by only four lower samples
# (36 kg at 1.5 .. 3.0 s, equal to each other) before 62 kg at 3.5 s, which is followed by
# five lower ones: the rule gives 3.5 s (with four samples it would give 1.0 s).
REFERENCE_MASS = [(0.0, 0.0), (1.0, 40.0), (1.5, 36.0), (3.0, 36.0), (3.5, 62.0), (5.0, 54.0), (7.0, 54.0)]
# Single-sided: fills to 63 kg at 4.5 s, then falls to 57 kg at 6 s: the rule gives 4.5 s,
# the last sample that still has five after it in 7 s.
SINGLE_SIDED_MASS = [(0.0, 0.0), (4.5, 63.0), (6.0, 57.0), (7.0, 57.0)]
STAB = {"reference": 3.5, "single-sided": 4.5}


def mass_reference(t):
    return piecewise(REFERENCE_MASS, t)


def mass_single_sided(t):
    return piecewise(SINGLE_SIDED_MASS, t)


# Per run: variant, replicate, scale of the mass curve, product d50/d80 [m], rotor drive [J],
# whether the hammers report wear, breakage by generation (None: no breakage object).
RUNS = [
    ("reference", 1, 1.00, 0.0130, 0.0200, 3.0e5, True, [(0, 500), (1, 400)]),
    ("reference", 2, 1.02, 0.0132, 0.0205, 3.1e5, True, [(0, 520), (1, 380)]),
    ("reference", 3, 0.97, 0.0137, 0.0210, 2.9e5, True, [(0, 480), (1, 410)]),
    ("single-sided", 1, 1.01, 0.0150, 0.0230, 2.5e5, True, [(0, 450), (1, 300), (2, 40)]),
    ("single-sided", 2, 1.04, 0.0155, 0.0240, 2.6e5, False, None),
]
FED, SINKS, FINES, IN_SYSTEM = 250.0, 150.0, 40.0, 60.0
FEED_D50, FEED_D80 = 0.1093, 0.2238

TABLE7_ROWS = [{"source": "plant", "d50_mm": 7.1, "d80_mm": 26, "degree50": 15.39, "degree80": 8.61},
               {"source": "edem", "d50_mm": 13.2, "d80_mm": 20.5, "degree50": 8.28, "degree80": 10.92}]


def run_id(variant, rep):
    return f"{variant}/r{rep}"


def part_drives(rotor):
    """Drive energy of each part [J]."""
    return {"rotor": rotor, "hammers_a.1": 1.0e4, "hammers_a.2": 1.2e4, "grate": 0.0}


def write_run(folder, variant, rep, scale, d50, d80, rotor, wear, gens):
    """summary.json, timeseries.csv and psd.csv of one done run."""
    os.makedirs(folder)
    drives = part_drives(rotor)
    parts = []
    for name, kind in PARTS:
        p = {"name": name, "kind": kind, "drive_energy_J": drives[name], "mean_power_W": drives[name] / 7.0,
             "peak_power_W": 2e5, "peak_torque_Nm": 5e3, "peak_force_N": 1e5}
        if kind != "fixed":
            p["mean_axial_torque_Nm"] = 1e3
            p["peak_axial_torque_Nm"] = 5e3
        if kind == "hinged":
            p["angle_rad"] = 0.1
        if wear and kind != "fixed":
            p["wear_volume_m3"] = {"rotor": 1e-9, "hammers_a.1": 2e-10, "hammers_a.2": 3e-10}[name]
            p["max_wear_depth_m"] = 1e-8
        parts.append(p)
    summary = {
        "scenario": "crusher", "completed": True, "seed": 100 + rep, "time_s": 7.0, "steps": 175000,
        "time_step_s": 4e-5, "particles": 5000,
        "mass_balance_kg": {"initial": 0, "fed": FED, "in_system": IN_SYSTEM, "through_sinks": SINKS,
                            "sinks": {"product": SINKS}, "left_domain": 0.0, "fines": FINES, "error": 1e-12},
        "feed": {"d50_m": FEED_D50, "d80_m": FEED_D80},
        "product": {"d50_m": d50, "d80_m": d80},
        "in_system": {"d50_m": 0.05, "d80_m": 0.09},
        "fragmentation_degree": {"D50/d50": FEED_D50 / d50, "D80/d80": FEED_D80 / d80},
        "stabilisation_time_s": STAB[variant],
        "wall_time_s": 800.0 + rep, "particle_steps_per_s": 3e6, "threads": 1,
        "energy_J": {"drive_work": 5e5, "dissipated_in_contacts": 4e5, "kinetic_end": 1e3, "elastic_end": 10,
                     "breakage": 1e3},
        "parts": parts,
    }
    if gens is not None:
        summary["breakage"] = {"breakage_events": sum(e for _, e in gens), "damage_events": 3000, "progeny": 8000,
                               "fines_mass_kg": FINES, "breakage_energy_J": 1000.0,
                               "by_generation": [{"generation": g, "events": e} for g, e in gens]}
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)

    curve = mass_reference if variant == "reference" else mass_single_sided
    base = ["time_s", "particles", "mass_system_kg", "mass_fed_kg", "mass_sinks_kg", "mass_lost_kg", "kinetic_J",
            "contacts", "wall_contacts", "list_builds", "feed_short_events", "breakage_events", "damage_events",
            "fines_mass_kg", "breakage_energy_J", "elastic_J", "dissipated_J", "drive_work_J"]
    def per_part(kind):
        """A part's columns: the axial torque only for a part with an axis (hinged or driven)."""
        return ["fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"] + (["axial_torque_Nm"] if kind != "fixed" else []) \
            + ["power_W", "energy_J", "angle_rad"]
    header = base + [f"{n}_{c}" for n, kind in PARTS for c in per_part(kind)]
    with open(os.path.join(folder, "timeseries.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for i, t in enumerate(TIMES):
            row = [f"{t:g}", 5000, repr(scale * curve(t)), 50.0 * t, 30.0 * t, 0, 100.0, 4000, 300, i, 0,
                   10 * i, 30 * i, 8.0 * t, 200.0 * t, 2.0, 8e4 * t, 1e5 * t]
            for name, kind in PARTS:
                power = drives[name] / 7.0
                row += [1.0, 2.0, 3.0, 0.0, 0.0, 10.0] + ([10.0] if kind != "fixed" else []) + [power, power * t, 0.1]
            w.writerow(row)

    # Sieves differ between runs; product passing of a Rosin-Rammler curve around d50.
    n_sieves = 14 + rep
    sieves = [1e-3 * (400.0 / (1.0 + 0.1 * rep)) ** (j / (n_sieves - 1)) * (1.0 + 0.1 * rep) for j in range(n_sieves)]
    x63 = d50 / math.log(2.0) ** (1 / 1.2)
    with open(os.path.join(folder, "psd.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["sieve_m", "feed_passing", "product_passing", "system_passing"])
        for s in sieves:
            feed = 1.0 - math.exp(-(s / 0.15) ** 2)
            prod = 1.0 - math.exp(-(s / x63) ** 1.2)
            system = "" if rep == 2 else repr(1.0 - math.exp(-(s / 0.06) ** 1.5))
            w.writerow([repr(s), repr(feed), repr(prod), system])


def make_study(root):
    """The study folder: study.json, the run folders, a reference PSD and README.md."""
    runs = []
    for variant, rep, scale, d50, d80, rotor, wear, gens in RUNS:
        d = f"runs/{variant}-r{rep}"
        write_run(os.path.join(root, d), variant, rep, scale, d50, d80, rotor, wear, gens)
        runs.append({"id": run_id(variant, rep), "variant": variant, "replicate": rep, "seed": 100 + rep,
                     "scenario": "crusher", "dir": d, "status": "done", "wall_s": 810.0 + rep,
                     "set": ["feed.0.rate=250 t/h"]})
    runs.append({"id": "single-sided/r3", "variant": "single-sided", "replicate": 3, "seed": 103,
                 "scenario": "crusher", "dir": "runs/single-sided-r3", "status": "failed", "wall_s": 12.0})
    with open(os.path.join(root, "plant.csv"), "w") as f:
        f.write("size_m,passing\n0.001,0.05\n0.005,0.3\n0.0071,0.5\n0.026,0.8\n0.1,1.0\n")
    with open(os.path.join(root, "README.md"), "w") as f:
        f.write("# Assumptions\n\nThe plant curve is assumed, see the paper.\n\n- hammers of steel\n")
    study = {
        "name": "synthetic", "title": "Synthetic study for the report test", "file": "studies/synthetic/study.yaml",
        "profile": "quick", "cores": 2, "wall_time_s": 5123.4, "runs": runs,
        "variants": [{"name": "reference", "label": "original hammers", "scenario": "crusher", "replicates": 3},
                     {"name": "single-sided", "label": "hammers on one side", "scenario": "crusher", "replicates": 3}],
        "report": {
            "psd": [{"title": "Product of each variant", "variants": ["reference", "single-sided"], "feed": True,
                     "reference_curves": [{"label": "plant product (assumed curve)", "file": "plant.csv"}]}],
            "table7": {"variant": "reference", "feed": {"d50_mm": 109.3, "d80_mm": 223.8}, "rows": TABLE7_ROWS},
            "mass": {"variants": ["reference", "single-sided"], "reference": "reference", "interval_s": 0.5, "count": 5,
                     "finding": "Paper: stabilisation took longer with single-sided hammers."},
            "compare": [{"title": "Hammer arrangement", "variants": ["reference", "single-sided"],
                         "note": "Single-sided hammers against the original ones."}],
            "sensitivity": {"base": "reference", "figures": ["d50_mm", "d80_mm", "mass_held_kg"],
                            "factors": [{"label": "hammer arrangement", "low": "single-sided", "high": "reference"},
                                        {"label": "feed rate (not run)", "low": "rate-lo", "high": "rate-hi"}]},
            "assumptions": "README.md",
        },
    }
    with open(os.path.join(root, "study.json"), "w") as f:
        json.dump(study, f, indent=1)


# ----------------------------------------------------------------------------- hand values

def hand_mass_held(variant, scale):
    """Mean of the recorded mass over the rows from the stabilisation moment on."""
    curve = mass_reference if variant == "reference" else mass_single_sided
    return mean([scale * curve(t) for t in TIMES if t >= STAB[variant]])


def hand_stabilisation(variant):
    """The §3.3 rule applied by hand: samples every 0.5 s from 0; first one with 5 lower after it."""
    curve = mass_reference if variant == "reference" else mass_single_sided
    samples = [curve(k * 0.5) for k in range(15)]  # 0 .. 7 s; rows fall on the sample times
    for k in range(len(samples) - 5):
        if all(s < samples[k] for s in samples[k + 1:k + 6]):
            return k * 0.5
    return None


def run_script(study_dir, env):
    return subprocess.run([PYTHON, SCRIPT, study_dir], capture_output=True, text=True, env=env, timeout=120)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def value(cell):
    return None if cell == "" else float(cell)


def main():
    with tempfile.TemporaryDirectory(prefix="study_report_test_") as tmp:
        env = dict(os.environ, MPLCONFIGDIR=os.path.join(tmp, "mpl"))
        root = os.path.join(tmp, "study")
        os.makedirs(root)
        make_study(root)
        res = run_script(root, env)
        check(res.returncode == 0, f"exit status 0 (got {res.returncode}; stderr: {res.stderr.strip()})")
        if res.returncode != 0:
            return
        out = os.path.join(root, "report")

        # --- table7.csv -------------------------------------------------------------
        t7 = read_csv(os.path.join(out, "table7.csv"))
        check(t7[0] == ["source", "d50_mm", "d80_mm", "degree50", "degree80"], f"table7.csv header {t7[0]}")
        check([r[0] for r in t7[1:]] == ["plant", "edem", "rubble", "rubble_sd"], f"table7.csv rows {[r[0] for r in t7[1:]]}")
        check(t7[1][1:] == ["7.1", "26", "15.39", "8.61"], f"plant row as given: {t7[1]}")
        ref_runs = [r for r in RUNS if r[0] == "reference"]
        d50s = [1e3 * r[3] for r in ref_runs]
        d80s = [1e3 * r[4] for r in ref_runs]
        deg50 = [FEED_D50 / r[3] for r in ref_runs]
        check(close(value(t7[3][1]), mean(d50s), 1e-9), f"rubble mean d50 {t7[3][1]} vs {mean(d50s)}")
        check(close(value(t7[4][1]), sample_sd(d50s), 1e-9), f"rubble sd d50 {t7[4][1]} vs {sample_sd(d50s)}")
        check(close(value(t7[3][2]), mean(d80s), 1e-9), f"rubble mean d80 {t7[3][2]} vs {mean(d80s)}")
        check(close(value(t7[3][3]), mean(deg50), 1e-9), f"rubble mean degree50 {t7[3][3]} vs {mean(deg50)}")

        # --- figures.csv ------------------------------------------------------------
        fig_rows = read_csv(os.path.join(out, "figures.csv"))
        check(fig_rows[0] == ["run", "variant", "replicate", "figure", "value"], f"figures.csv header {fig_rows[0]}")
        body = fig_rows[1:]
        figures = {(r[0], r[3]): value(r[4]) for r in body}
        names = sorted({r[3] for r in body})
        done_ids = [run_id(r[0], r[1]) for r in RUNS]
        check(len(body) == len(done_ids) * len(names) and len(figures) == len(body),
              f"figures.csv has one row per (done run, figure): {len(body)} rows, {len(names)} figures")
        check(sorted({r[0] for r in body}) == sorted(done_ids), "figures.csv lists exactly the done runs")
        for need in ("d50_mm", "stabilisation_time_s", "mass_held_kg", "specific_energy_kWh_t",
                     "wear_hammers_a.1_mm3", "wear_hammers_mean_mm3", "events_gen2", "mass_balance_rel"):
            check(need in names, f"figure {need} in figures.csv")
        for variant, rep, scale, d50, d80, rotor, wear, gens in RUNS:
            rid = run_id(variant, rep)
            stab = figures.get((rid, "stabilisation_time_s"))
            check(stab == hand_stabilisation(variant) and stab == STAB[variant],
                  f"{rid}: stabilisation time {stab} vs hand {hand_stabilisation(variant)}")
            held = figures.get((rid, "mass_held_kg"))
            check(close(held, hand_mass_held(variant, scale), 1e-9),
                  f"{rid}: mass held {held} vs hand {hand_mass_held(variant, scale)}")
            drive = sum(part_drives(rotor).values())
            se = drive / 3.6e6 / ((SINKS + FINES) / 1000.0)
            check(close(figures.get((rid, "specific_energy_kWh_t")), se, 1e-12),
                  f"{rid}: specific energy {figures.get((rid, 'specific_energy_kWh_t'))} vs {se}")
            hw = figures.get((rid, "wear_hammers_mean_mm3"))
            check(close(hw, 0.25 if wear else None, 1e-12), f"{rid}: mean hammer wear {hw}")

        # --- summary.csv ------------------------------------------------------------
        sm = read_csv(os.path.join(out, "summary.csv"))
        check(sm[0] == ["variant", "figure", "n", "mean", "sd", "min", "max"], f"summary.csv header {sm[0]}")
        summ = {(r[0], r[1]): r for r in sm[1:]}
        check(summ[("reference", "d50_mm")][2] == "3", "summary n of reference d50 is 3")
        check(summ[("single-sided", "d50_mm")][2] == "2", "summary n of single-sided d50 is 2")
        check(summ[("single-sided", "breakage_events")][2] == "1" and summ[("single-sided", "breakage_events")][4] == "",
              f"summary single-sided breakage_events n=1, blank sd: {summ[('single-sided', 'breakage_events')]}")
        check(close(value(summ[("reference", "d50_mm")][4]), sample_sd(d50s), 1e-9), "summary sd of reference d50")

        # --- mass.csv: relative mass ----------------------------------------------------
        mrows = read_csv(os.path.join(out, "mass.csv"))
        mass = {r[0]: dict(zip(mrows[0], r)) for r in mrows[1:]}
        held_ref = mean([hand_mass_held(v, s) for v, _, s, *_ in RUNS if v == "reference"])
        held_ss = mean([hand_mass_held(v, s) for v, _, s, *_ in RUNS if v == "single-sided"])
        check(close(value(mass["reference"]["mass_held_kg"]), held_ref, 1e-9), "mean mass held of reference")
        check(close(value(mass["single-sided"]["relative_mass_pct"]), 100.0 * held_ss / held_ref, 1e-9),
              f"relative mass {mass['single-sided']['relative_mass_pct']} vs {100.0 * held_ss / held_ref}")
        check(close(value(mass["reference"]["relative_mass_pct"]), 100.0, 1e-12), "relative mass of reference is 100")

        # --- images and documents ---------------------------------------------------------
        for name in ("psd_1.png", "mass.png", "relative_mass.png", "power.png", "tornado.png",
                     "breakage_generations.png"):
            path = os.path.join(out, name)
            ok = os.path.isfile(path)
            if ok:
                with open(path, "rb") as f:
                    ok = f.read(8) == b"\x89PNG\r\n\x1a\n"
            check(ok, f"{name} exists and is a PNG")
        check(not [n for n in os.listdir(out) if n.endswith(".part")], "no .part files left")
        with open(os.path.join(out, "report.md"), encoding="utf-8") as f:
            md = f.read()
        check("single-sided/r3" in md and "failed" in md, "report.md lists the failed run")
        check("stabilisation took longer with single-sided than with reference" in md,
              "report.md states rubble's stabilisation finding")
        check("The plant curve is assumed" in md, "report.md includes the assumptions file")
        check("![" in md and "(mass.png)" in md, "report.md references mass.png relatively")
        check("within 1e-9 relative" in md and "All 5 done runs" in md, "report.md states the mass balance closes")
        with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
            page = f.read()
        check('src="http' not in page, "report.html has no external image")
        check(page.count("data:image/png;base64,") == 6, "report.html embeds the 6 images")
        check("<table>" in page and "single-sided/r3" in page, "report.html has tables and the failed run")

        # --- a sparse study: nulls, missing files, runs not done ---------------------------
        sparse = os.path.join(tmp, "sparse")
        os.makedirs(os.path.join(sparse, "runs", "a"))
        os.makedirs(os.path.join(sparse, "runs", "b"))  # done, but without summary.json
        with open(os.path.join(sparse, "runs", "a", "summary.json"), "w") as f:
            json.dump({"scenario": "x", "product": None, "feed": None, "mass_balance_kg": {"fed": None},
                       "parts": [{"name": "rotor", "kind": "moving", "drive_energy_J": None}],
                       "stabilisation_time_s": None}, f)
        with open(os.path.join(sparse, "study.json"), "w") as f:
            json.dump({"name": "sparse", "runs": [
                {"id": "v/r1", "variant": "v", "replicate": 1, "dir": "runs/a", "status": "done"},
                {"id": "v/r2", "variant": "v", "replicate": 2, "dir": "runs/b", "status": "done"},
                {"id": "v/r3", "variant": "v", "replicate": 3, "dir": "runs/c", "status": "pending"},
                {"id": "w/r1", "variant": "w", "replicate": 1, "dir": "runs/d", "status": "interrupted"}],
                "report": {"psd": [{"variants": ["v", "w"], "feed": True,
                                    "reference_curves": [{"label": "gone", "file": "nope.csv"}]}],
                           "table7": {"variant": "v", "rows": TABLE7_ROWS},
                           "mass": {"variants": ["v", "w"]},
                           "compare": [{"title": "c", "variants": ["v", "w"]}],
                           "sensitivity": {"base": "v", "figures": ["d50_mm"],
                                           "factors": [{"low": "w", "high": "v"}]}}}, f)
        res = run_script(sparse, env)
        check(res.returncode == 0, f"sparse study: exit 0 (got {res.returncode}; stderr: {res.stderr.strip()})")
        if res.returncode == 0:
            with open(os.path.join(sparse, "report", "report.md"), encoding="utf-8") as f:
                smd = f.read()
            check(all(x in smd for x in ("v/r2", "v/r3", "w/r1", "pending", "interrupted")),
                  "sparse study: report.md lists the runs without data")
            t7s = read_csv(os.path.join(sparse, "report", "table7.csv"))
            check([r[0] for r in t7s[1:]] == ["plant", "edem", "rubble", "rubble_sd"] and t7s[3][1:] == ["", "", "", ""],
                  f"sparse study: table7.csv with blank rubble rows {t7s}")

        # --- bad study.json ---------------------------------------------------------------
        bad = os.path.join(tmp, "bad")
        os.makedirs(bad)
        with open(os.path.join(bad, "study.json"), "w") as f:
            f.write('{"name": "x", "runs": [')
        res = run_script(bad, env)
        lines = res.stderr.strip().splitlines()
        check(res.returncode == 2, f"malformed study.json: exit 2 (got {res.returncode})")
        check(len(lines) == 1 and lines[0].startswith("study_report: ") and
              os.path.join(bad, "study.json") in lines[0], f"malformed study.json: message {res.stderr!r}")
        res = run_script(os.path.join(tmp, "nowhere"), env)
        check(res.returncode == 2 and "study.json" in res.stderr, f"missing study.json: exit 2 ({res.stderr!r})")


if __name__ == "__main__":
    main()
    print(f"{PASSED} passed, {len(FAILED)} failed")
    sys.exit(1 if FAILED or PASSED == 0 else 0)
