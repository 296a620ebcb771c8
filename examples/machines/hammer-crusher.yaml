# A small hammer crusher built from the generators: a rotor of three discs with pins, eight
# free hammers hung on the pins (two gaps x four around), a bar grate under the rotor and a
# closed housing of planes (rocks leave the hammers at the tip speed). Copper ore (the paper's lithology mix) is fed from above at a mass
# rate, breaks by the Tavares model (Table 6 presets), and what passes the grate is the
# product (sink under it). The rotor turns about y at 750 rpm, reached over 0.2 s; the
# hammers swing out under the centrifugal field, held by nothing but their pins (with a
# little viscous pin friction, `damping`, so that the swing started at rest dies out).
#
# Outputs: product.csv / psd.csv / summary.json (product d50, d80, fragmentation degree, mass
# in the crusher over time), timeseries.csv with torque (about the part and its axis), power
# and work per part (rotor, hammers.1..4, hammers_b.1..4, grate), and walls_*.vtu with wear
# per triangle.
#
# Fixed hammers for comparison: replace each `hinge:` block by `attach: rotor`.
name: hammer-crusher
seed: 7
materials: {include: ../../materials/kghm-copper-ore.yaml}
contact: {model: hertz_mindlin, rolling: cdt_edem}
domain: {min: [-0.35, -0.15, -0.45], max: [0.35, 0.15, 1.5]}
time: {step: 1e-5 s, end: 1.0 s}
geometry:
  - {name: housing, type: box, material: cast_steel, min: [-0.3, -0.12, -0.5], max: [0.3, 0.12, 1.4], open: [bottom]}
  - name: rotor
    type: generator
    material: cast_steel
    generator: rotor
    parameters: {disc_radius: 150 mm, disc_thickness: 20 mm, disc_count: 3, disc_spacing: 100 mm,
                 pin_circle_radius: 120 mm, pin_radius: 12 mm, pins_per_disc: 4}
    rotate: [90 deg, 0, 0]          # generator axis z -> world -y
    motion:
      - rotate: {axis: [0, 1, 0], point: [0, 0, 0], speed: 750 rpm, ramp: 0.2 s}
  - name: hammers
    type: generator
    material: cast_steel
    generator: hammer
    parameters: {length: 120 mm, width: 60 mm, thickness: 40 mm, pin_offset: 20 mm}
    rotate: [90 deg, 0, 0]
    translate: [0.12, 0.05, 0]      # on the pin at +x in the gap at y = +50 mm
    hinge: {on: rotor, pin: [0.12, 0.05, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 0.5}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_b
    type: generator
    material: cast_steel
    generator: hammer
    parameters: {length: 120 mm, width: 60 mm, thickness: 40 mm, pin_offset: 20 mm}
    rotate: [90 deg, 0, 0]
    translate: [0.12, -0.05, 0]
    hinge: {on: rotor, pin: [0.12, -0.05, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 0.5}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: grate
    type: generator
    material: cast_steel
    generator: grate
    parameters: {bar_width: 15 mm, bar_height: 20 mm, length: 240 mm, gap: 25 mm, width: 600 mm}
    translate: [0, 0, -0.26]
feed:
  - name: ore
    region: {type: box, min: [-0.25, -0.1, 0.35], max: [-0.05, 0.1, 0.55]}
    rate: 20 t/h
    velocity: [0, 0, -2 m/s]
    lithology: {dolomite: 0.4, sandstone: 0.4, shale: 0.2}
    size_classes:
      - {range: [40 mm, 56 mm], fraction: 0.5}
      - {range: [56 mm, 80 mm], fraction: 0.5}
sinks:
  - {name: product, type: plane, point: [0, 0, -0.32], normal: [0, 0, -1]}
breakage:
  model: tavares
  min_fragment: 8 mm
  materials:
    dolomite: {preset: dolomite}
    sandstone: {preset: sandstone}
    shale: {preset: shale}
output: {every: 0.02 s, checkpoint_every: 0.5 s, wear_coefficient: 1e-12}
analysis: {stabilisation_interval: 0.1 s}
