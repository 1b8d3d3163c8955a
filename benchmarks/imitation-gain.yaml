# The paper's networks taught by frontier-gain instead of the privileged oracle: the imitation + PPO recipe of
# benchmarks/paper-imitation.yaml with `teacher: frontier-gain` (the gain explorer's target from the agent's own map,
# docs/training.md, "Imitation"), one seed each of s-ans-fc and s-ans, beside their oracle-taught rows.
#   symnav reproduce benchmarks/imitation-gain.yaml --train-missing   # writes results/imitation-gain
# The runs train into training.train_dir/<domain>/<policy>/seed0/{imitation,ppo} and ship into
# training.checkpoints/imitation-ppo/<domain>/<policy>/seed0/ (a checkpoint root of their own: the oracle-taught runs
# of the same recipe keep theirs). frontier's evaluations are copied from results/paper-imitation; the report shows
# the oracle-taught networks of that benchmark side by side.
name: imitation-gain
steps: 1000
seeds: 5
training:
  recipe: imitation-ppo
  teacher: frontier-gain
  imitation_steps: 400000
  imitation: {augment: true}
  steps: 100000
  ppo: {lr: 5.0e-05, critic_warmup: 10}
  envs: 4
  train_dir: runs/imitation-gain
  checkpoints: checkpoints/teacher-frontier-gain
  runs:
    - {policy: s-ans-fc, domain: procedural-small}
    - {policy: s-ans, domain: procedural-small}
table2:
  policies: [frontier, frontier-gain, s-ans-fc, s-ans]
  trained_on: procedural-small
  tests: [procedural-small/test, procedural-large/test, mp3d/test, s3dis/all]
reuse: [results/paper-imitation]
compare: [results/paper-imitation]
ablation: {policies: []}
appendix: {policies: []}
analysis: {critic_policies: [], symmetry_policies: []}
paths: {policies: [], layouts: []}
orderings: []
