# expect: study-unknown-scenario.yaml:8 | 'crusher' | jaw
# commands: check study
name: bad
cores: 1
scenarios:
  jaw: {file: ../../../studies/doroszuk-krol-2022/lab-jaw-crusher.yaml}
variants:
  - {name: a, scenario: crusher}
