# The inclined plane of the paper's Figure 4: a rock sample on a plate that tilts at a set
# rate; the angle at which the sample starts to move. The plate (300 x 300 mm, a dolomite
# liner as in Figure 4b; set geometry.0.material for another) lies in z = 0 and turns about
# its edge x = -0.15 m (the y axis through it) at 2 deg/s from t = 0.2 s; the sample is a
# 40 mm dolomite sphere resting on it (incline-sample.xyz).
# summary.json, measurements.onset: angle_deg at which the sample had moved 0.2 mm on the plate,
# and whether it rolled or slid. For a sphere this angle measures rolling resistance, not
# sliding friction: a sphere rolls once tan(angle) exceeds the rolling friction mu_r and
# slides once it exceeds the sliding friction mu_s, whichever comes first
# (docs/calibration.md). The paper measured mu_s on flat-faced samples that cannot roll; a
# sphere on this stand reads mu_s only when mu_r > mu_s. The stand uses the elastic-plastic
# rolling spring (epsd2): a constant directional torque has no spring; cdt_relative acts only
# against relative rotation, so on a plate that turns with the sphere resting on it, it lets the sphere creep
# from about 13 deg whatever mu_r is (measured here). Tests:
# Calibration.InclinedPlaneReadsRollingOrSlidingFriction.
name: inclined-plane
seed: 1
materials: {include: ../../materials/kghm-copper-ore.yaml}
interactions:   # the pairs the stand can measure (Table 5), in pouring-stand.yaml's order, so that a
                # calibration sets the same key in both (sample and plate of one rock: that rock's pair)
  - {materials: [dolomite, dolomite],   restitution: 0.116, sliding_friction: 0.6, rolling_friction: 0.4}
  - {materials: [sandstone, sandstone], restitution: 0.145, sliding_friction: 0.8, rolling_friction: 0.2}
  - {materials: [shale, shale],         restitution: 0.096, sliding_friction: 0.7, rolling_friction: 0.7}
contact: {model: hertz_mindlin, rolling: epsd2}
domain: {min: [-0.4, -0.3, -0.4], max: [0.4, 0.3, 0.4]}
time: {step: 2e-5 s, end: 17 s}
geometry:
  - name: plate
    type: generator
    material: dolomite
    generator: plate
    parameters: {size_x: 300 mm, size_y: 300 mm}
    motion:
      - rotate: {axis: [0, -1, 0], point: [-0.15, 0, 0], speed: 2 deg/s, start: 0.2 s}
particles:
  - {file: incline-sample.xyz, material: dolomite}   # particles.0.material=sandstone for another rock
measure:
  - {name: onset, type: onset, part: plate, threshold: 0.2 mm, start: 0.2 s, end_run: true}   # the run ends at the onset
output: {every: 0.05 s, vtk: false, plots: false}
