# Young's modulus of the rock from the confined uniaxial compression of its bulk (Figures 6-7):
# the piston's force against its displacement, fitted to a measured curve (CSV with columns
# displacement_m, force_N), on compression-bed.yaml: the same settled fill in every evaluation
# (a fresh pour at each trial modulus packs differently, and the curve then jumps; see that
# file's header).
#   build/bin/rubble calibrate studies/calibration/calibration-compression.yaml
# TARGET: as shipped, rubble's own curve of the stand at Table 4's dolomite (E = 1.38e8 Pa:
# reference/compression-bed-dolomite-synthetic.csv), so the calibration must give 1.38e8 back
# (an identifiability check). Put the laboratory's curve there instead.
# Poisson's ratio barely changes a confined compression curve (docs/calibration.md): it is not
# fitted here; add it as a second parameter (materials.0.poisson_ratio) if a curve shows it.
name: compression-dolomite
stand: compression-bed.yaml
parameters:
  - {name: E, key: materials.0.youngs_modulus, bounds: [5e7, 5e8], start: 3e8}
targets:
  - {name: force, curve: {file: reference/compression-bed-dolomite-synthetic.csv, x: displacement_m, y: force_N},
     output: press.csv}
objective: relative
replicates: 1
seed: 1
method: cobyla
budget: 12
cores: 2
profiles:
  # the pipeline in a few minutes: few evaluations, no uncertainty scan
  quick: {budget: 4, scan: false}
