# expect: calibration-unknown-stand.yaml:11 | pourr | pour, incline
# commands: check calibrate
name: bad
stands:
  - {name: pour, file: ../../../studies/calibration/pouring-stand.yaml}
  - {name: incline, file: ../../../studies/calibration/inclined-plane.yaml, replicates: 1}
parameters:
  - {name: mu_r, key: interactions.0.rolling_friction, bounds: [0.1, 0.9]}
targets:
  - {stand: incline, name: onset, summary: measurements.onset.angle_deg, value: 22}
  - {stand: pourr, name: poured, summary: measurements.lower.mass_kg, value: 1.5}
