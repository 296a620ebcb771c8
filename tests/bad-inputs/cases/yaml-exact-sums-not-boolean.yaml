# expect: yaml-exact-sums-not-boolean.yaml:6 | contact.exact_sums | maybe
# commands: check run
name: bad
seed: 1
materials: {include: ../../../materials/kghm-copper-ore.yaml}
contact: {model: hertz_mindlin, rolling: cdt_edem, exact_sums: maybe}
domain: {min: [-0.05, -0.05, -0.05], max: [0.25, 0.25, 0.3]}
time: {step: 2e-5 s, end: 0.002 s}
geometry:
  - {name: box, type: box, material: cast_steel, min: [0, 0, 0], max: [0.2, 0.2, 0.25], open: [top]}
feed:
  - name: ore
    region: {type: box, min: [0.01, 0.01, 0.10], max: [0.19, 0.19, 0.20]}
    total_mass: 0.1 kg
    rate: 40 t/h
    lithology: {dolomite: 1}
    size_classes:
      - {range: [8 mm, 11.3 mm], fraction: 0.5}
      - {range: [11.3 mm, 16 mm], fraction: 0.5}
output: {every: 0.001 s, vtk: false, plots: false}
