# expect: calibration-stand-replicates.yaml:6 | replicates | 1
# commands: check calibrate
name: bad
stands:
  - {name: pour, file: ../../../studies/calibration/pouring-stand.yaml}
  - {name: incline, file: ../../../studies/calibration/inclined-plane.yaml, replicates: 2}
parameters:
  - {name: mu_r, key: interactions.0.rolling_friction, bounds: [0.1, 0.9]}
targets:
  - {stand: incline, name: onset, summary: measurements.onset.angle_deg, value: 22}
