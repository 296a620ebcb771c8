# expect: calibration-key-not-in-one-stand.yaml:8 | interactions.4.rolling_friction | inclined-plane.yaml | stands:
# commands: check calibrate
name: bad
stands:
  - {name: pour, file: ../../../studies/calibration/pouring-stand.yaml}
  - {name: incline, file: ../../../studies/calibration/inclined-plane.yaml, replicates: 1}
parameters:
  - {name: mu_r, key: interactions.4.rolling_friction, bounds: [0.1, 0.9]}
targets:
  - {stand: incline, name: onset, summary: measurements.onset.angle_deg, value: 22}
