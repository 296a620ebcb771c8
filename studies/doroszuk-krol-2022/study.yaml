# The study of Doroszuk & Krol (2022), Minerals 12, 244, sections 3.1-3.3, with rubble:
#   build/bin/rubble study studies/doroszuk-krol-2022/study.yaml            # the full study
#   build/bin/rubble study studies/doroszuk-krol-2022/study.yaml --profile quick   # the pipeline in a minute
# README.md beside this file gives every assumption with its reason, the cost, and the results
# of the full profile (committed under results/).
name: doroszuk-krol-2022
title: "Doroszuk & Krol (2022): laboratory jaw, MAKRUM 40.80 against the plant, single-sided hammers"
cores: 2
threads_per_run: 1
scenarios:
  jaw: {file: lab-jaw-crusher.yaml, cost: 3}
  crusher: {file: makrum-40-80.yaml, cost: 10}
variants:
  # section 3.1: the four laboratory batches, each class at its mean size
  - {name: jaw-shale, label: "jaw: shale 15.1 kg", scenario: jaw,
     set: ["feed.0.total_mass=15.1 kg", "feed.0.lithology={shale: 1}"]}
  - {name: jaw-sandstone, label: "jaw: sandstone 12.2 kg", scenario: jaw,
     set: ["feed.0.total_mass=12.2 kg", "feed.0.lithology={sandstone: 1}"]}
  - {name: jaw-dolomite, label: "jaw: dolomite 9.2 kg", scenario: jaw,
     set: ["feed.0.total_mass=9.2 kg", "feed.0.lithology={dolomite: 1}"]}
  - {name: jaw-mixed, label: "jaw: mixed ore 25 kg (40/40/20)", scenario: jaw,
     set: ["feed.0.total_mass=25 kg", "feed.0.lithology={dolomite: 0.4, sandstone: 0.4, shale: 0.2}"]}
  # section 3.2: the industrial crusher against the plant, three replicates as the paper
  - {name: reference, label: "original hammers", scenario: crusher, replicates: 3, seed: 101}
  # section 3.3: single-sided hammers of 60 % mass on the same rotor, same seeds (same feed)
  - name: single-sided
    label: "single-sided hammers (60 % mass)"
    scenario: crusher
    replicates: 3
    seed: 101
    set:
      - "geometry.2.generator=single_sided_hammer"
      - "geometry.3.generator=single_sided_hammer"
      - "geometry.4.generator=single_sided_hammer"
      - "geometry.2.parameters={length: 280 mm, width: 160 mm, thickness: 120 mm, pin_offset: 50 mm, keep: 0.6, neck: 100 mm, face: -y}"
      - "geometry.3.parameters={length: 280 mm, width: 160 mm, thickness: 120 mm, pin_offset: 50 mm, keep: 0.6, neck: 100 mm, face: -y}"
      - "geometry.4.parameters={length: 280 mm, width: 160 mm, thickness: 120 mm, pin_offset: 50 mm, keep: 0.6, neck: 100 mm, face: -y}"
  # what the numbers depend on: resolution, re-breakage of young fragments
  - {name: coarse, label: "resolution 20 mm", scenario: crusher, seed: 101, set: ["breakage.min_fragment=20 mm"]}
  - {name: rebreak, label: "young fragments break again after 5 ms", scenario: crusher, seed: 101,
     set: ["breakage.rebreak_after=5 ms"]}
  # sensitivity, one factor at a time by -20 % / +20 % (seed of reference/r1)
  - {name: rate-lo, label: "feed rate -20 %", scenario: crusher, seed: 101, set: ["feed.0.rate=85.71 t/h"]}
  - {name: rate-hi, label: "feed rate +20 %", scenario: crusher, seed: 101, set: ["feed.0.rate=128.57 t/h"]}
  - {name: speed-lo, label: "rotor speed -20 %", scenario: crusher, seed: 101, set: ["geometry.1.motion.0.rotate.speed=480 rpm"]}
  - {name: speed-hi, label: "rotor speed +20 %", scenario: crusher, seed: 101, set: ["geometry.1.motion.0.rotate.speed=720 rpm"]}
  - name: gap-lo
    label: "grate gap -20 % (32 mm)"
    scenario: crusher
    seed: 101
    set: ["geometry.5.parameters.gap=32 mm", "geometry.6.parameters.gap=32 mm", "geometry.7.parameters.gap=32 mm",
          "geometry.5.parameters.bar_width=45.37 mm", "geometry.6.parameters.bar_width=45.37 mm",
          "geometry.7.parameters.bar_width=45.37 mm"]
  - name: gap-hi
    label: "grate gap +20 % (48 mm)"
    scenario: crusher
    seed: 101
    set: ["geometry.5.parameters.gap=48 mm", "geometry.6.parameters.gap=48 mm", "geometry.7.parameters.gap=48 mm",
          "geometry.5.parameters.bar_width=31.65 mm", "geometry.6.parameters.bar_width=31.65 mm",
          "geometry.7.parameters.bar_width=31.65 mm"]
profiles:
  # the whole pipeline, scenario to report, in about a minute on 2 cores (the tests run it):
  # short runs, one replicate; it checks files, tables and the mass balance, not the physics
  quick:
    replicates: 2
    variants: [jaw-shale, jaw-mixed, reference, single-sided, coarse, rebreak, rate-lo, rate-hi]
    set:
      jaw: ["time.end=0.4 s", "output.every=0.02 s", "output.checkpoint_every=0.2 s"]
      crusher: ["time.end=0.3 s", "output.every=0.02 s", "output.checkpoint_every=0.1 s"]
report:
  assumptions: README.md
  psd:
    - {title: "Laboratory jaw crusher (section 3.1): feed and product of each batch", feed: true,
       variants: [jaw-shale, jaw-sandstone, jaw-dolomite, jaw-mixed]}
    - title: "MAKRUM 40.80 (section 3.2): feed and product, beside the plant's and EDEM's d50 and d80"
      feed: true
      variants: [reference, single-sided]
      reference_curves:
        - {label: "plant feed D50, D80 (Table 7)", file: reference/plant-feed-points.csv}
        - {label: "plant product d50, d80 (Table 7)", file: reference/plant-product-points.csv}
        - {label: "EDEM product d50, d80 (Table 7)", file: reference/edem-product-points.csv}
  table7:
    variant: reference
    feed: {d50_mm: 109.3, d80_mm: 223.8}
    rows:
      - {source: plant, d50_mm: 7.1, d80_mm: 26, degree50: 15.39, degree80: 8.61}
      - {source: edem, d50_mm: 13.2, d80_mm: 20.5, degree50: 8.28, degree80: 10.92}
  mass:
    variants: [reference, single-sided]
    reference: reference
    interval_s: 0.5
    count: 5
    finding: "Paper (section 3.3): with single-sided hammers the mass inside the crusher took longer to stabilise, and after stabilisation it was almost 2 % higher than the reference mass."
  compare:
    - {title: "Resolution: fragments resolved down to 14 mm (reference) and 20 mm", variants: [reference, coarse],
       note: "Below the resolution, fragments go to the fines ledger with the t-family size distribution of their event. If d50 and d80 move little between the two, the product sizes do not hinge on the resolution."}
    - {title: "Re-breakage of young fragments", variants: [reference, rebreak],
       note: "Reference: a fragment cannot break again during Table 6's global damping time (0.5 s). Variant: it may break again 5 ms after its birth (about two Hertz contact times of a 100 mm fragment), as EDEM's documentation implies, which scales the forces of young fragments over the damping time but does not say that it locks them."}
  sensitivity:
    base: reference
    figures: [d50_mm, d80_mm, mass_held_kg]
    factors:
      - {label: "feed rate +-20 %", low: rate-lo, high: rate-hi}
      - {label: "rotor speed +-20 %", low: speed-lo, high: speed-hi}
      - {label: "grate gap +-20 %", low: gap-lo, high: gap-hi}
