# Calibrated by `rubble calibrate studies/calibration/calibration-stage1-dolomite.yaml` (14 evaluations, objective 6.948).
# The stand's whole material table at the best parameters; include it from a scenario:
#   materials: {include: calibrated.yaml}
#   mu_s (interactions.0.sliding_friction) = 0.597217 +- 0.0299
#   mu_r (interactions.0.rolling_friction) = 0.397691 +- 0.025
source: rubble calibrate stage1-dolomite
materials:
  - {name: sandstone, youngs_modulus: 43500000 Pa, poisson_ratio: 0.25, density: 2050 kg/m3}
  - {name: shale, youngs_modulus: 93000000 Pa, poisson_ratio: 0.29999999999999999, density: 2100 kg/m3}
  - {name: dolomite, youngs_modulus: 138000000 Pa, poisson_ratio: 0.34999999999999998, density: 2130 kg/m3}
  - {name: cast_steel, youngs_modulus: 210000000000 Pa, poisson_ratio: 0.29999999999999999, density: 4000 kg/m3}
  - {name: plexiglass, youngs_modulus: 3200000000 Pa, poisson_ratio: 0.34999999999999998, density: 1190 kg/m3}
interactions:
  - {materials: [sandstone, sandstone], restitution: 0.14499999999999999, sliding_friction: 0.80000000000000004, rolling_friction: 0.20000000000000001}
  - {materials: [sandstone, shale], restitution: 0.104, sliding_friction: 0.754, rolling_friction: 0.5}
  - {materials: [sandstone, dolomite], restitution: 0.115, sliding_friction: 0.72199999999999998, rolling_friction: 0.5}
  - {materials: [sandstone, cast_steel], restitution: 0.19400000000000001, sliding_friction: 0.751, rolling_friction: 0}
  - {materials: [sandstone, plexiglass], restitution: 0.099000000000000005, sliding_friction: 0.55600000000000005, rolling_friction: 0}
  - {materials: [shale, shale], restitution: 0.096000000000000002, sliding_friction: 0.69999999999999996, rolling_friction: 0.69999999999999996}
  - {materials: [shale, dolomite], restitution: 0.115, sliding_friction: 0.66200000000000003, rolling_friction: 0.5}
  - {materials: [shale, cast_steel], restitution: 0.13800000000000001, sliding_friction: 0.56200000000000006, rolling_friction: 0}
  - {materials: [shale, plexiglass], restitution: 0.096000000000000002, sliding_friction: 0.441, rolling_friction: 0}
  - {materials: [dolomite, dolomite], restitution: 0.11600000000000001, sliding_friction: 0.59721707835159488, rolling_friction: 0.39769063822909934}
  - {materials: [dolomite, cast_steel], restitution: 0.152, sliding_friction: 0.60799999999999998, rolling_friction: 0}
  - {materials: [dolomite, plexiglass], restitution: 0.088999999999999996, sliding_friction: 0.47999999999999998, rolling_friction: 0}
