# The paper's experiments on symnav's domains (issue 5):
#   symnav reproduce benchmarks/paper.yaml --out results/paper
# Re-running the same command resumes: finished training runs, evaluation episodes, analyses and figures are kept.
# Trained policies are read from (and, when missing, trained into) training.train_dir/<domain>/<policy>-seed<k>,
# the folders scripts/train_all.sh writes.
name: paper
steps: 1000          # T, low-level steps per episode
seeds: 5             # evaluation runs ("five runs" in the paper)
training:
  steps: 500000      # the same budget for every run (20,000 global decisions)
  envs: 4
  train_dir: runs/train
  runs:
    - {policy: ans, domain: procedural-small, seeds: [0, 1, 2]}
    - {policy: s-ans, domain: procedural-small, seeds: [0, 1, 2]}
    - {policy: e-ans, domain: procedural-small}
    - {policy: g-ans, domain: procedural-small}
    - {policy: fbe-rl, domain: procedural-small}
    - {policy: s-ans-fc, domain: procedural-small}
    - {policy: ans, domain: mp3d}
    - {policy: s-ans, domain: mp3d}
table2:
  policies: [fbe, fbe-rl, ans, s-ans, s-ans-fc, frontier, random]
  trained_on: procedural-small
  tests: [procedural-small/test, mp3d/test, s3dis/all]
ablation:
  policies: [ans, s-ans, e-ans, g-ans]
appendix:
  policies: [ans, s-ans]
  trained_on: mp3d
  tests: [mp3d/test, procedural-small/test]
analysis:
  critic_policies: [ans, s-ans]
  symmetry_policies: [ans, s-ans, e-ans, g-ans, fbe-rl, s-ans-fc]
  rotations: 24
  angle_deg: 30
  states_from: fbe   # the same states for every network: FBE's evaluation episodes
  episodes: 8        # the first 8 episodes of each test set, run 0
  states: 64
paths:
  scenes: mp3d/test
  episodes: [0, 1, 2, 3]
  policies: [ans, s-ans]
  layouts: [procedural-small/train, procedural-large/test, mp3d/test, s3dis/all]
  layouts_per_domain: 4
