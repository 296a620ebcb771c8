# The two-box pouring stand of the paper's Figure 8: the 0.8-1.6 cm fraction lies in the upper
# box; the gate under its floor opening slides away; the ore pours into the lower box.
# Built from the pouring_stand and gate generators; walls of plexiglass, as the paper's.
# measurements.lower: the mass in the lower box against time (timeseries column lower_kg),
# the poured mass (mass_kg at the end) and the flow time (flow_time_s: from 5 % to 95 % of the
# poured mass). Calibrated with it: sliding and rolling friction (stage 1: each lithology's own
# pair, calibration-stage1-*.yaml; stage 2: one rolling friction shared by the cross pairs,
# calibration-stage2.yaml). The `interactions` below are the pairs those files fit; their
# values here are Table 5's.
# Choices (the paper gives no dimensions): upper box 200 x 200 x 250 mm inside, a 100 x 100 mm
# opening in the middle of its floor 400 mm above the lower box's floor, lower box
# 400 x 400 x 250 mm; 3 kg of ore (8-11.3 and 11.3-16 mm at 50/50) fed into the upper box by
# 0.3 s and left to settle until the gate opens at 0.6 s (the fill's kinetic energy is then
# below 2e-4 J, measured), sliding 150 mm along +x at 0.5 m/s; 2.7 s in all (2.1 s of flow).
# Step 3e-5 s: 29 % of the Rayleigh time of the smaller class (1.05e-4 s at 9.65 mm; EDEM
# advises 20-40 %). Cost: one run about 29 s on one core (docs/calibration.md). The ore is set by the calibration files (`feed.0.lithology`); as shipped, the
# paper's mixed ore (40/40/20).
name: pouring-stand
seed: 1
materials: {include: ../../materials/kghm-copper-ore.yaml}
interactions:
  - {materials: [dolomite, dolomite],   restitution: 0.116, sliding_friction: 0.6,   rolling_friction: 0.4}
  - {materials: [sandstone, sandstone], restitution: 0.145, sliding_friction: 0.8,   rolling_friction: 0.2}
  - {materials: [shale, shale],         restitution: 0.096, sliding_friction: 0.7,   rolling_friction: 0.7}
  - {materials: [dolomite, sandstone],  restitution: 0.115, sliding_friction: 0.722, rolling_friction: 0.5}
  - {materials: [dolomite, shale],      restitution: 0.115, sliding_friction: 0.662, rolling_friction: 0.5}
  - {materials: [shale, sandstone],     restitution: 0.104, sliding_friction: 0.754, rolling_friction: 0.5}
# skin 4 mm (the smaller class's radius; the default is 0.4 of it): the falling ore moves its
# half-skin in a few steps, and the lists were rebuilt every 13-17 steps; with 4 mm a pour takes
# 29 s instead of 35 s on one core (measured 2026-12-17, dolomite, seed 1)
contact: {model: hertz_mindlin, rolling: cdt_edem, skin: 4 mm}
domain: {min: [-0.25, -0.25, -0.02], max: [0.3, 0.25, 0.7]}
time: {step: 3e-5 s, end: 2.7 s}
geometry:
  - name: stand
    type: generator
    material: plexiglass
    generator: pouring_stand
    parameters: {upper_size: [200 mm, 200 mm, 250 mm], lower_size: [400 mm, 400 mm, 250 mm], drop_height: 400 mm,
                 opening_x: 100 mm, opening_y: 100 mm}
  - name: gate
    type: generator
    material: plexiglass
    generator: gate
    parameters: {opening_x: 100 mm, opening_y: 100 mm, drop_height: 400 mm, overlap: 10 mm}
    motion:
      - translate: {velocity: [0.5 m/s, 0, 0], start: 0.6 s, stop: 0.9 s}
feed:
  - name: ore
    region: {type: box, min: [-0.09, -0.09, 0.42], max: [0.09, 0.09, 0.64]}
    total_mass: 3 kg
    rate: 40 t/h
    velocity: [0, 0, 0]
    lithology: {dolomite: 0.4, sandstone: 0.4, shale: 0.2}
    size_classes:
      - {range: [8 mm, 11.3 mm], fraction: 0.5}
      - {range: [11.3 mm, 16 mm], fraction: 0.5}
measure:
  - {name: lower, type: region_mass, region: {type: box, min: [-0.2, -0.2, 0], max: [0.2, 0.2, 0.25]}}
output: {every: 0.02 s, vtk: false, plots: false}
