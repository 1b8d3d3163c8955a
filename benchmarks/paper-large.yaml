# The PPO-only networks of benchmarks/paper.yaml (their seed-0 runs) on the larger homes of procedural-large/test
# (issue 15): the shift in scale that paper.yaml does not test. Same recipe, same shipped weights
# (training.checkpoints/ppo/procedural-small/<policy>/seed0/, SHA-256 checked against results/paper-large/weights.json):
#   symnav reproduce benchmarks/paper-large.yaml      # writes results/paper-large
# The report of benchmarks/paper-imitation.yaml shows these results in its PPO-only column beside results/paper's.
name: paper-large
steps: 1000          # T, low-level steps per episode
seeds: 5             # evaluation runs ("five runs" in the paper)
training:
  recipe: ppo
  steps: 500000      # paper.yaml's budget: these are its runs
  envs: 4
  train_dir: runs/train
  checkpoints: checkpoints
  runs:
    - {policy: ans, domain: procedural-small}
    - {policy: s-ans, domain: procedural-small}
    - {policy: e-ans, domain: procedural-small}
    - {policy: g-ans, domain: procedural-small}
    - {policy: fbe-rl, domain: procedural-small}
    - {policy: s-ans-fc, domain: procedural-small}
table2:
  policies: [fbe, fbe-rl, ans, s-ans, s-ans-fc]   # frontier, random and oracle: results/paper-imitation
  trained_on: procedural-small
  tests: [procedural-large/test]
ablation:
  policies: [ans, s-ans, e-ans, g-ans]
appendix:
  policies: []       # paper.yaml's appendix (trained on MP3D) tests on mp3d/test and procedural-small/test only
  trained_on: mp3d
  tests: []
analysis:
  critic_policies: [ans, s-ans]
  symmetry_policies: [ans, s-ans, e-ans, g-ans, fbe-rl, s-ans-fc]
  rotations: 24
  angle_deg: 30
  states_from: fbe
  episodes: 8
  states: 64
paths:
  scenes: procedural-large/test
  episodes: [0, 1, 2, 3]
  policies: [ans, s-ans]
  layouts: [procedural-small/train, procedural-large/test]
  layouts_per_domain: 4
orderings:
  - {claim: "Table 2, out of distribution", chain: [s-ans, ans, fbe], tests: [procedural-large/test]}
  - {claim: "the ablation", chain: [s-ans, e-ans, g-ans, ans], tests: [procedural-large/test]}
  - {claim: "ours: the fully convolutional actor", chain: [s-ans-fc, s-ans], tests: [procedural-large/test]}
compare: [results/paper-imitation]
