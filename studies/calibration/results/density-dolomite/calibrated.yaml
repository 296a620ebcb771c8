# Calibrated by `rubble calibrate studies/calibration/calibration-density.yaml` (15 evaluations, objective 5.907e-05).
# The stand's whole material table at the best parameters; include it from a scenario:
#   materials: {include: calibrated.yaml}
#   density (materials.0.density) = 2136.25 +- 37.2
source: rubble calibrate density-dolomite
materials:
  - {name: dolomite, youngs_modulus: 138000000 Pa, poisson_ratio: 0.34999999999999998, density: 2136.25 kg/m3}
  - {name: cast_steel, youngs_modulus: 210000000000 Pa, poisson_ratio: 0.29999999999999999, density: 4000 kg/m3}
interactions:
  - {materials: [dolomite, dolomite], restitution: 0.11600000000000001, sliding_friction: 0.59999999999999998, rolling_friction: 0.40000000000000002}
  - {materials: [dolomite, cast_steel], restitution: 0.152, sliding_friction: 0.60799999999999998, rolling_friction: 0}
