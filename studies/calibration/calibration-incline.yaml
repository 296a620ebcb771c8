# Identifiability on the inclined plane (inclined-plane.yaml): the rolling friction of
# dolomite on dolomite from the angle at which a dolomite sphere starts to roll. The target
# is rubble's own reading at Table 5's value (mu_r = 0.4: 22.14 deg, measured with the shipped
# stand), so the calibration must give back 0.4 from a start at 0.2; replace it with a
# measured angle to calibrate. (A sphere reads mu_r here, not the sliding friction: see the
# stand's header.) One replicate: the stand has no randomness.
#   build/bin/rubble calibrate studies/calibration/calibration-incline.yaml
name: incline-rolling-dolomite
stand: inclined-plane.yaml
parameters:
  - {name: mu_r, key: interactions.0.rolling_friction, bounds: [0.05, 0.55], start: 0.2}
targets:
  - {name: onset_angle, summary: measurements.onset.angle_deg, value: 22.142, uncertainty: 0.1}
objective: relative
replicates: 1
method: cobyla
budget: 14
cores: 2
profiles:
  quick: {budget: 8}
