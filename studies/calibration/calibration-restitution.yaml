# The contact restitution of dolomite on cast steel that reproduces the paper's ellipse
# reading (Table 3: 0.152), on the drop stand restitution-drop.yaml.
#   build/bin/rubble calibrate studies/calibration/calibration-restitution.yaml
# With the paper's soft rock moduli a contact lasts about 1 ms, and gravity acts on the sample
# during it: the apex reading is a little below the contact's restitution, so the contact
# needs a slightly larger value than the reading. One replicate: the drop has no randomness.
name: restitution-dolomite-steel
stand: restitution-drop.yaml
parameters:
  - {name: e, key: interactions.0.restitution, bounds: [0.05, 0.5], start: 0.3}
targets:
  - {name: ellipse_reading, summary: measurements.drop.restitution_ellipse, value: 0.152, uncertainty: 0.002}
objective: relative
replicates: 1
method: cobyla
budget: 20
cores: 2
profiles:
  quick: {budget: 16}
