# Breakage-heavy benchmark (issue 5): an industrial hammer crusher built from the generators,
# hit by a charge of 2,000 rocks of 100-300 mm (the paper's lithology mix, Tavares Table 6
# presets) that breaks into fragments resolved down to 3 mm. Run it with
#   bash bench/breakage_heavy.sh            (one summary line; bench/README.md, "The breakage-heavy case")
#   build/bin/rubble run bench/breakage-heavy.yaml --threads 1 [--set time.end=0.25]
#
# Machine: rotor of 8 discs of 500 mm radius, 200 mm apart (1.43 m long), turning about +y at
# 600 rpm from the start (no ramp); in each of its 7 gaps 4 free hammers (280 x 160 x 120 mm,
# 42 kg, hinged on pins at 420 mm) reach 650 mm: tip speed 40.8 m/s, 28 hammers in all. Under
# it a bar grate (40 mm bars, 40 mm gaps) 50 mm below the tip circle, the product sink under
# the grate, a closed housing of planes (1.6 x 1.46 m, open at the bottom).
# Charge: breakage-heavy.xyz.gz, made by
#   /usr/bin/python3 bench/make_breakage_charge.py bench/breakage-heavy.xyz.gz
# 2,000 rocks (7.5 t) of 100-300 mm, mass spread evenly over log size, 2 dolomite : 2 sandstone :
# 1 shale, packed at a solid fraction of 0.37 in a column over the rotor (z = 0.78-6.3 m),
# all moving down at 15 m/s. The first rocks reach the hammers at about 0.01 s.
# Time step: 4.5e-6 s. The Rayleigh check allows 1.30e-5 s for 3 mm fragments (40 % of
# T_R(dolomite, 3 mm)); the impact check asks for at least 8 steps in the Hertz contact of a
# 3 mm fragment at the fastest speed in the machine (bound 54.8 m/s: 3.87e-5 s, so <= 4.8e-6 s).
# (Until 2026-12-17 young sibling fragments of 3 mm also blew up at 1e-5 s and above; their
# spring's stiffness is now capped for the step: docs/benchmarks.md, "The step with breakage".
# With `breakage.min_fragment: 10 mm` the checks allow 1.6e-5 s.)
# Skin 20 mm (0.4 x the smallest rock radius, the default), the fastest of 6, 10 and 20 mm here.
name: breakage-heavy
seed: 5
materials: {include: ../materials/kghm-copper-ore.yaml}
contact: {model: hertz_mindlin, rolling: cdt_edem, skin: 20 mm}
domain: {min: [-1.0, -0.9, -1.0], max: [1.0, 0.9, 8.5]}
time: {step: 4.5e-6 s, end: 0.2 s}
geometry:
  - {name: housing, type: box, material: cast_steel, min: [-0.8, -0.73, -1.0], max: [0.8, 0.73, 8.0], open: [bottom]}
  - name: rotor
    type: generator
    material: cast_steel
    generator: rotor
    parameters: {disc_radius: 500 mm, disc_thickness: 30 mm, disc_count: 8, disc_spacing: 200 mm,
                 pin_circle_radius: 420 mm, pin_radius: 35 mm, pins_per_disc: 4}
    rotate: [90 deg, 0, 0]
    motion:
      - rotate: {axis: [0, 1, 0], point: [0, 0, 0], speed: 600 rpm}
  - name: hammers_a
    type: generator
    material: cast_steel
    generator: hammer
    parameters: &hammer {length: 280 mm, width: 160 mm, thickness: 120 mm, pin_offset: 50 mm}
    rotate: [90 deg, 0, 0]
    translate: [0.42, -0.6, 0]
    hinge: {on: rotor, pin: [0.42, -0.6, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_b
    type: generator
    material: cast_steel
    generator: hammer
    parameters: *hammer
    rotate: [90 deg, 0, 0]
    translate: [0.42, -0.4, 0]
    hinge: {on: rotor, pin: [0.42, -0.4, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_c
    type: generator
    material: cast_steel
    generator: hammer
    parameters: *hammer
    rotate: [90 deg, 0, 0]
    translate: [0.42, -0.2, 0]
    hinge: {on: rotor, pin: [0.42, -0.2, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_d
    type: generator
    material: cast_steel
    generator: hammer
    parameters: *hammer
    rotate: [90 deg, 0, 0]
    translate: [0.42, 0.0, 0]
    hinge: {on: rotor, pin: [0.42, 0.0, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_e
    type: generator
    material: cast_steel
    generator: hammer
    parameters: *hammer
    rotate: [90 deg, 0, 0]
    translate: [0.42, 0.2, 0]
    hinge: {on: rotor, pin: [0.42, 0.2, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_f
    type: generator
    material: cast_steel
    generator: hammer
    parameters: *hammer
    rotate: [90 deg, 0, 0]
    translate: [0.42, 0.4, 0]
    hinge: {on: rotor, pin: [0.42, 0.4, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: hammers_g
    type: generator
    material: cast_steel
    generator: hammer
    parameters: *hammer
    rotate: [90 deg, 0, 0]
    translate: [0.42, 0.6, 0]
    hinge: {on: rotor, pin: [0.42, 0.6, 0], axis: [0, 1, 0], density: 7800 kg/m3, limits: [-150 deg, 150 deg],
            damping: 1}
    copies: {count: 4, axis: [0, 1, 0], point: [0, 0, 0]}
  - name: grate
    type: generator
    material: cast_steel
    generator: grate
    parameters: {bar_width: 40 mm, bar_height: 60 mm, length: 1460 mm, gap: 40 mm, width: 1600 mm}
    translate: [0, 0, -0.70]
particles:
  - {file: breakage-heavy.xyz.gz}
sinks:
  - {name: product, type: plane, point: [0, 0, -0.85], normal: [0, 0, -1]}
breakage:
  model: tavares
  min_fragment: 3 mm
  materials:
    dolomite: {preset: dolomite}
    sandstone: {preset: sandstone}
    shale: {preset: shale}
output: {every: 0.01 s, checkpoint_every: 0, vtk: false, plots: false}
analysis: {stabilisation_interval: 0.01 s}
