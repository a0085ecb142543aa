# The paper's moving-obstacle experiment (§4.2, Table 5): both speed scalings x 5
# iterations of 5-minute runs in paper mode; iteration k uses seed first_seed + k.
name: seed_table5
rows:
  - label: simulation 0.5v
    scenario: seed_dynamic_50.yaml
  - label: simulation 0.1v
    scenario: seed_dynamic_10.yaml
iterations: 5
first_seed: 1
workers: 2
