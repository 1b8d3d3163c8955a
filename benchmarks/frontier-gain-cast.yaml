# The explorers that score frontier cells with a learned exact gain (predictor target cast; docs/experiments.md,
# "Benchmarking the explorers"), on the test splits of Table 2 beside the classical and learned policies:
#   symnav reproduce benchmarks/frontier-gain-cast.yaml --out results/frontier-gain-cast
# frontier-gain is evaluated with each cast predictor, explorers.predictors/<arch>/seed<k>/ (`symnav predictor
# train --target cast` writes them); its ceiling is frontier-gain-cast-oracle; the must-hold rule judges the
# default architecture over its seeds against the baseline.
# s-ans and s-ans-fc are the imitation + PPO networks of benchmarks/paper-imitation.yaml, each file's SHA-256
# checked against results/frontier-gain/weights.json; the evaluations that results/paper-imitation holds with the
# same episodes, seeds, agent and weights (frontier, random, s-ans, s-ans-fc) are copied from there, not run again.
name: frontier-gain-cast
steps: 1000          # T, low-level steps per episode
seeds: 5             # evaluation runs
training:            # the recipe of benchmarks/paper-imitation.yaml: its shipped weights
  recipe: imitation-ppo
  teacher: oracle
  imitation_steps: 400000
  imitation: {augment: true}
  steps: 100000
  ppo: {lr: 5.0e-05, critic_warmup: 10}
  envs: 4
  train_dir: runs/imitation-ppo
  checkpoints: checkpoints
  runs:
    - {policy: s-ans, domain: procedural-small, seeds: [0, 1, 2]}
    - {policy: s-ans-fc, domain: procedural-small, seeds: [0, 1, 2]}
table2:
  policies: [frontier, random, frontier-gain-cast-oracle, s-ans-fc, s-ans]   # the cast twin: privileged
  trained_on: procedural-small
  tests: [procedural-small/test, procedural-large/test, mp3d/test, s3dis/all]
explorers:
  policy: frontier-gain
  predictors: checkpoints/predictor-cast
  runs:
    - {arch: p4-unet, seeds: [0, 1, 2]}
    - {arch: plain-unet, seeds: [0, 1, 2]}
  default: p4-unet     # judged by the must-hold rule
  baseline: frontier
  worst_ratio: 0.95
reuse: [results/paper-imitation]
# no ablation, appendix, analysis, paths or orderings
ablation: {policies: []}
appendix: {policies: []}
analysis: {critic_policies: [], symmetry_policies: []}
paths: {policies: [], layouts: []}
orderings: []
