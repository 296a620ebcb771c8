# Stage 2 of the paper's friction calibration (section 2.2): the own pairs keep their stage-1
# values (here Table 5's), the cross pairs' sliding friction is the mean of the own pairs'
# (0.6, 0.8, 0.7: 0.7), and one rolling friction shared by all cross pairs (`tied`) is fitted
# to the mixed ore's experiment (40/40/20) on the pouring stand.
#   build/bin/rubble calibrate studies/calibration/calibration-stage2.yaml
# TARGETS: as shipped, rubble's own readings at a shared cross-pair rolling friction of 0.5
# (Table 5's cross pairs), so the calibration must give 0.5 back (seeds 1-3): poured 1.1114 kg
# (sd 0.0655), t50 1.0582 s (sd 0.0348); the uncertainties are those sd over sqrt(3). Put the
# laboratory's numbers here instead.
# Why t50 (the time half the poured mass took) and not the flow time t95 - t05: the flow time's
# end is chaotic (a gate that jams and unjams) and not converged in the step; with it, COBYLA
# from 0.2 stopped at 0.194 +- 0.071, the objective's noise hiding the trend (measured
# 2026-12-17: the flow time ranged 0.71-1.42 s between neighbouring points). The presearch (a
# 4-point grid, 0.1-0.9) starts COBYLA near the trend's minimum.
name: stage2-cross-pairs
stand: pouring-stand.yaml
set: ["interactions.3.sliding_friction=0.7", "interactions.4.sliding_friction=0.7", "interactions.5.sliding_friction=0.7"]
parameters:
  - {name: mu_r_cross, key: interactions.3.rolling_friction, tied: [interactions.4.rolling_friction, interactions.5.rolling_friction],
     bounds: [0.1, 0.9], start: 0.2}
targets:
  - {name: poured_mass, summary: measurements.lower.mass_kg, value: 1.1114, uncertainty: 0.0378}
  - {name: t50, summary: measurements.lower.t50_s, value: 1.0582, uncertainty: 0.0201}
objective: uncertainty
replicates: 3
seed: 1
method: cobyla
presearch: 4   # 0.1, 0.367, 0.633, 0.9: not the synthetic truth 0.5, whose runs, seeds and all, would
               # repeat the targets exactly (measured: a 5-point grid gave 7e-6 there)
budget: 12
tolerance: 0.004   # a third of the frictions' uncertainty: finer steps only chase the pour's noise
cores: 2
profiles:
  quick: {set: ["feed.0.total_mass=0.6 kg", "time.end=2.1 s"], replicates: 1, presearch: 3, budget: 4, scan: false}
