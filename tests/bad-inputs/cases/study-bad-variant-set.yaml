# expect: study-bad-variant-set.yaml | variant 'b' | feed.0.total_mas
# commands: check study
name: bad
cores: 1
scenarios:
  jaw: {file: ../../../studies/doroszuk-krol-2022/lab-jaw-crusher.yaml}
variants:
  - {name: a, scenario: jaw}
  - {name: b, scenario: jaw, set: ["feed.0.total_mas=3 kg"]}
