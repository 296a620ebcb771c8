# Stage 1 of the paper's friction calibration (section 2.2): the dolomite-dolomite pair's sliding
# and rolling friction from the pouring stand filled with dolomite alone (pouring-stand.yaml),
# fitted to the poured mass and the flow time.
#   build/bin/rubble calibrate studies/calibration/calibration-stage1-dolomite.yaml
# TARGETS: as shipped, rubble's own readings of the stand at Table 5's values (the mean of
# seeds 1-3, from make-synthetic-targets.sh), so the calibration must give Table 5 back
# (an identifiability check): poured 1.5377 kg (sd 0.0549 over the seeds), flow time 1.2448 s (sd 0.0676);
# the uncertainties are those sd over sqrt(3). Put the laboratory's poured mass and flow time here instead.
name: stage1-dolomite
stand: pouring-stand.yaml
set: ["feed.0.lithology={dolomite: 1}"]
parameters:
  - {name: mu_s, key: interactions.0.sliding_friction, bounds: [0.1, 0.9], start: 0.3}
  - {name: mu_r, key: interactions.0.rolling_friction, bounds: [0.1, 0.9], start: 0.7}
targets:
  - {name: poured_mass, summary: measurements.lower.mass_kg, value: 1.5377, uncertainty: 0.032}
  - {name: flow_time, summary: measurements.lower.flow_time_s, value: 1.2448, uncertainty: 0.039}
objective: relative
replicates: 3
seed: 1
method: bobyqa
budget: 24
cores: 2
profiles:
  # the pipeline in a few minutes: a smaller sample, one replicate, few evaluations
  quick: {set: ["feed.0.total_mass=0.6 kg", "time.end=2.4 s"], replicates: 1, budget: 6, scan: false}
  # identifiability in about half an hour on 2 cores: the full sample, one replicate (seed 1)
  identify: {replicates: 1, budget: 12}
  # the paper's hand-run sweep of 0.1-0.9, as a map of the objective
  grid: {method: grid, grid: 9, replicates: 1}
