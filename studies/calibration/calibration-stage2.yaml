# Stage 2 of the paper's friction calibration (section 2.2): the own pairs keep their stage-1
# values (here Table 5's), the cross pairs' sliding friction is the mean of the own pairs'
# (0.6, 0.8, 0.7: 0.7), and one rolling friction shared by all cross pairs (`tied`) is fitted
# to the mixed ore's experiment (40/40/20) on the pouring stand.
#   build/bin/rubble calibrate studies/calibration/calibration-stage2.yaml
# TARGETS: as shipped, rubble's own readings at a shared cross-pair rolling friction of 0.5
# (Table 5's cross pairs), so the calibration must give 0.5 back: poured 1.1114 kg (sd 0.0655), flow time 1.3850 s (sd 0.2351); the uncertainties are those sd over sqrt(3). Put the laboratory's numbers here instead.
name: stage2-cross-pairs
stand: pouring-stand.yaml
set: ["interactions.3.sliding_friction=0.7", "interactions.4.sliding_friction=0.7", "interactions.5.sliding_friction=0.7"]
parameters:
  - {name: mu_r_cross, key: interactions.3.rolling_friction, tied: [interactions.4.rolling_friction, interactions.5.rolling_friction],
     bounds: [0.1, 0.9], start: 0.2}
targets:
  - {name: poured_mass, summary: measurements.lower.mass_kg, value: 1.1114, uncertainty: 0.0378}
  - {name: flow_time, summary: measurements.lower.flow_time_s, value: 1.3850, uncertainty: 0.1357}
objective: relative
replicates: 3
seed: 1
method: cobyla
budget: 12
tolerance: 0.004   # a third of the frictions' uncertainty: finer steps only chase the pour's noise
cores: 2
profiles:
  quick: {set: ["feed.0.total_mass=0.6 kg", "time.end=2.1 s"], replicates: 1, budget: 4, scan: false}
