# expect: study-missing-scenario.yaml:6 | nothere.yaml | does not exist
# commands: check study
name: bad
cores: 1
scenarios:
  jaw: {file: nothere.yaml}
variants:
  - {name: a, scenario: jaw}
