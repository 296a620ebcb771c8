# A paddle turning in a box of ore, with a free flap hinged at its tip: the machine-part
# features in one small case. The paddle is a plate on a part that rotates about y at
# 60 rpm (reached over 0.1 s); the flap rides on the paddle's pin and swings under
# gravity, the centrifugal field and the particles' blows, between stops at +-90 degrees.
# timeseries.csv gets force, torque (about the part and its axis), power and work per part;
# summary.json the totals and the wear (Archard) per part; walls_*.vtu the parts in motion
# with wear per triangle.
name: paddle-mixer
seed: 3
materials: {include: ../../materials/kghm-copper-ore.yaml}
contact: {model: hertz_mindlin, rolling: cdt_edem}
domain: {min: [-0.05, -0.05, -0.05], max: [0.35, 0.25, 0.5]}
time: {step: 2e-5 s, end: 0.6 s}
geometry:
  - {name: box, type: box, material: cast_steel, min: [0, 0, 0], max: [0.3, 0.2, 0.4], open: [top]}
  - name: paddle
    type: plate
    material: cast_steel
    corners: [[0.05, 0.02, 0.16], [0.25, 0.02, 0.16], [0.25, 0.18, 0.16], [0.05, 0.18, 0.16]]
    motion:
      - rotate: {axis: [0, 1, 0], point: [0.15, 0, 0.16], speed: 60 rpm, ramp: 0.1 s}
  - name: flap
    type: plate
    material: cast_steel
    corners: [[0.25, 0.02, 0.16], [0.29, 0.02, 0.16], [0.29, 0.18, 0.16], [0.25, 0.18, 0.16]]
    hinge:
      on: paddle
      pin: [0.25, 0, 0.16]
      axis: [0, 1, 0]
      mass: 0.2 kg
      centroid: [0.27, 0.1, 0.16]
      inertia: [4.27e-4, 2.67e-5, 4.53e-4, 0, 0, 0] # thin 40 x 160 mm plate, kg m^2
      limits: [-90 deg, 90 deg]
feed:
  - name: ore
    region: {type: box, min: [0.02, 0.02, 0.32], max: [0.28, 0.18, 0.39]}
    total_mass: 3 kg
    rate: 40 t/h
    velocity: [0, 0, -1 m/s]
    lithology: {sandstone: 0.5, dolomite: 0.5}
    size_classes:
      - {range: [11.3 mm, 16 mm], fraction: 1}
output: {every: 0.02 s, checkpoint_every: 0.3 s, wear_coefficient: 1e-12}
