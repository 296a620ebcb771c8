# Particle density from the bulk density of a poured fill (bulk-density.yaml, the paper's
# 15 x 15 cm cylinder, section 2.2): the density of the rock particles that makes the fill
# struck level with the rim weigh what the laboratory weighed (measurements.whole).
#   build/bin/rubble calibrate studies/calibration/calibration-density.yaml
# TARGET: as shipped, rubble's own reading of the stand at Table 4's dolomite (2130 kg/m3,
# seed 1: 1130.0 kg/m3 over the whole cylinder), so the calibration must give 2130 back (an
# identifiability check). Put the laboratory's bulk density there instead, with its
# uncertainty, and replicates: 3.
name: density-dolomite
stand: bulk-density.yaml
parameters:
  - {name: density, key: materials.0.density, bounds: [1500, 3500], start: 3000}
targets:
  - {name: bulk_density, summary: measurements.whole.bulk_density_kg_m3, value: 1130.0, uncertainty: 10}
objective: relative
replicates: 1
seed: 1
method: cobyla
budget: 10
cores: 2
profiles:
  quick: {budget: 4, scan: false}
