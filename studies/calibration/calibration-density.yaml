# Particle density from the bulk density of a poured fill (bulk-density.yaml, the paper's
# 15 x 15 cm cylinder, section 2.2): the density of the rock particles that makes the fill
# struck level with the rim weigh what the laboratory weighed (measurements.whole).
#   build/bin/rubble calibrate studies/calibration/calibration-density.yaml
# The pour is 6 kg at 40 t/h (the stand alone pours 3.8 kg): the cylinder must overflow at every
# density within the bounds, or the reading is the poured mass over the volume, whatever the
# density (measured: 3.8 kg read the same bulk density at 3000 and 3400 kg/m3).
# TARGET: as shipped, rubble's own reading of the stand at Table 4's dolomite (2130 kg/m3,
# seed 1: 1041.16 kg/m3 over the whole cylinder, with the cdt_edem rolling form and the stand's
# default skin of 3.36 mm since 2026-12-18; 1032.90 with the 1.93 mm before, 1112.07 with the
# former cdt), so the calibration must give 2130 back (an
# identifiability check). Put the laboratory's bulk density there instead, with its
# uncertainty, and replicates: 3.
name: density-dolomite
stand: bulk-density.yaml
set: ["feed.0.total_mass=6 kg", "feed.0.rate=40 t/h"]
parameters:
  - {name: density, key: materials.0.density, bounds: [1500, 3000], start: 2800}
targets:
  - {name: bulk_density, summary: measurements.whole.bulk_density_kg_m3, value: 1041.16, uncertainty: 10}
objective: relative
replicates: 1
seed: 1
method: cobyla
budget: 10
cores: 2
profiles:
  quick: {budget: 4, scan: false}
