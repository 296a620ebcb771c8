# expect: curve-not-a-number.csv:3 | abc
# commands: check calibrate
name: bad
stand: ../../../studies/calibration/compression.yaml
parameters:
  - {name: E, key: materials.0.youngs_modulus, bounds: [1e7, 1e9]}
targets:
  - {name: force, curve: {file: ../data/curve-not-a-number.csv, x: displacement_m, y: force_N}, output: press.csv}
