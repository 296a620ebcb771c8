# expect: calibration-profile-set-list.yaml:12 | profile | each stand
# commands: check calibrate
# args: --profile quick
name: bad
stands:
  - {name: pour, file: ../../../studies/calibration/pouring-stand.yaml}
  - {name: incline, file: ../../../studies/calibration/inclined-plane.yaml, replicates: 1}
parameters:
  - {name: mu_r, key: interactions.0.rolling_friction, bounds: [0.1, 0.9]}
targets:
  - {stand: incline, name: onset, summary: measurements.onset.angle_deg, value: 22}
profiles: {quick: {set: ["feed.0.total_mass=0.6 kg"]}}
