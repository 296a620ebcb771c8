# Stage 1 of the paper's friction calibration (section 2.2): the dolomite-dolomite pair's sliding
# and rolling friction, from the pouring stand filled with dolomite alone (pouring-stand.yaml:
# the poured mass and the flow time, the paper's two numbers) together with the inclined plane
# (inclined-plane.yaml: a dolomite sphere on a dolomite plate), run twice:
#  * roll: the sphere as it is; it starts to move at tan(angle) = min(mu_r, mu_s);
#  * slide: the sample cannot roll (the pair's rolling friction 5, a stand for the paper's
#    flat-faced samples); it slides at tan(angle) = mu_s.
# Why: the pouring stand's two numbers do not separate the two frictions. Measured: a fit to
# them alone, started away from Table 5, ended at mu_s 0.448, mu_r 0.742 for dolomite with the former cdt (Table 5:
# 0.6, 0.4), with the same poured mass and flow time; with the rolling incline added, mu_r was
# pinned but mu_s ran to its bound (0.9), the pour being nearly blind to it at fixed mu_r
# (docs/calibration.md).
#   build/bin/rubble calibrate studies/calibration/calibration-stage1-dolomite.yaml
# TARGETS: as shipped, rubble's own readings of the stands at Table 5's values, so the
# calibration must give Table 5 back (an identifiability check). Pouring stand (the mean of
# seeds 1-3, from make-synthetic-targets.sh): poured 1.1582 kg (sd 0.0462 over the seeds), flow time 1.2402 s (sd 0.0650);
# Incline (no randomness: one run an evaluation): the sphere rolled at 22.142 deg; the sample
# that cannot roll slid at 31.248 deg.
# Put the laboratory's poured mass, flow time and onset angles here instead.
name: stage1-dolomite
stands:
  - {name: pour, file: pouring-stand.yaml, set: ["feed.0.lithology={dolomite: 1}"]}
  - {name: roll, file: inclined-plane.yaml, replicates: 1,
     set: [geometry.0.material=dolomite, particles.0.material=dolomite, time.end=22 s]}   # 22 s: to 42 deg, tan = 0.9
  - {name: slide, file: inclined-plane.yaml, replicates: 1,
     set: [geometry.0.material=dolomite, particles.0.material=dolomite, time.end=22 s, interactions.0.rolling_friction=5]}
parameters:
  - {name: mu_s, key: interactions.0.sliding_friction, bounds: [0.1, 0.9], start: 0.3}
  - {name: mu_r, key: interactions.0.rolling_friction, bounds: [0.1, 0.9], start: 0.7, stands: [pour, roll]}
targets:
  - {stand: pour, name: poured_mass, summary: measurements.lower.mass_kg, value: 1.1582, uncertainty: 0.0267}
  - {stand: pour, name: flow_time, summary: measurements.lower.flow_time_s, value: 1.2402, uncertainty: 0.0375}
  - {stand: roll, name: roll_angle, summary: measurements.onset.angle_deg, value: 22.142, uncertainty: 0.1}
  - {stand: slide, name: slide_angle, summary: measurements.onset.angle_deg, value: 31.248, uncertainty: 0.1}
objective: uncertainty   # residuals over the targets' uncertainties: the precise incline angles weigh more than the noisy pour
replicates: 3
seed: 1
method: bobyqa
presearch: 5   # a 5 x 5 grid first (0.1, 0.3, ..., 0.9): the optimiser starts at its best
presearch_stands: [roll, slide]   # on the inclines alone: 25 points in about 2 min; with the
                                  # pours, 3 x 3 points took 7.6 min and their best was on the plateau
                                  # mu_r > mu_s, where BOBYQA stalled (measured 2026-12-17)
budget: 24
tolerance: 0.004   # a third of the frictions' uncertainty: finer steps only chase the pour's noise
cores: 2
profiles:
  # the pipeline in a few minutes: a smaller sample, one replicate, few evaluations
  quick: {set: {pour: ["feed.0.total_mass=0.6 kg", "time.end=2.1 s"]}, replicates: 1, budget: 6, scan: false}
  # identifiability in well under an hour on 2 cores: the full sample, one replicate (seed 1)
  identify: {replicates: 1, budget: 16}
  # the paper's hand-run sweep of 0.1-0.9, as a map of the objective
  grid: {method: grid, grid: 9, replicates: 1}
