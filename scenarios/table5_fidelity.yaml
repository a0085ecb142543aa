# Which reading of the paper's obstacle frequency reproduces Table 5? (issue 9)
# x(t) = 1 + 0.7 sin(2 pi 0.0006 dt): dt in ms gives 0.6 Hz, a tenth of it 0.06 Hz.
# Paper mode (snapshot at leg start, nothing re-checked), both speed scalings, both
# latency models, 20 seeds, 5-minute runs that stop at first contact. Each seed starts
# the cylinder at a phase drawn from it (far half of its stroke), as a lab run starts
# whenever it starts. Run it with:
#   rmini sweep scenarios/table5_fidelity.yaml            # -> results/table5_fidelity/report.md
# The results and the reading they favour are in the README ("Table 5 fidelity").
name: table5_fidelity
scenario: seed_dynamic_50.yaml
seeds: {first: 1, count: 20}
duration_s: 300
random_obstacle_phase: true
grid:
  moving_obstacles[0].harmonic.frequency_hz: [0.06, 0.6]
  speed_scaling: [0.5, 0.1]
  planning.latency: [fixed, measured]
