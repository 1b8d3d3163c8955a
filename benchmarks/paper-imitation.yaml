# The paper's experiments again (issue 15), every network trained with the imitation + PPO recipe
# (docs/training.md, "Imitation"): DAgger on the privileged oracle's labels, then PPO fine-tuning from that.
#   symnav reproduce benchmarks/paper-imitation.yaml  # writes results/paper-imitation
# Learned networks are evaluated with the weights shipped in
# training.checkpoints/imitation-ppo/<domain>/<policy>/seed<k>/, each file's SHA-256 checked against
# results/paper-imitation/weights.json; the seed-0 runs on procedural-small are those of the learning issue
# (scripts/train_imitation_ppo.sh, shipped by scripts/ship_and_validate.sh). A run whose weights are not shipped is
# named with its estimated training time; --train-missing trains it into
# training.train_dir/<domain>/<policy>/seed<k>/{imitation,ppo}, the folders of scripts/train_imitation_ppo.sh, and
# ships it. Re-running the same command resumes: training stages, evaluation episodes, analyses and figures are kept.
name: paper-imitation
steps: 1000          # T, low-level steps per episode
seeds: 5             # evaluation runs ("five runs" in the paper)
training:
  recipe: imitation-ppo
  teacher: oracle
  imitation_steps: 400000   # DAgger, the same budget for every run
  imitation: {augment: true}
  steps: 100000             # then PPO from the imitation export: 500,000 environment steps in all
  ppo: {lr: 5.0e-05, critic_warmup: 10}
  envs: 4
  train_dir: runs/imitation-ppo
  checkpoints: checkpoints
  runs:
    - {policy: ans, domain: procedural-small, seeds: [0, 1, 2]}
    - {policy: s-ans, domain: procedural-small, seeds: [0, 1, 2]}
    - {policy: s-ans-fc, domain: procedural-small, seeds: [0, 1, 2]}
    - {policy: e-ans, domain: procedural-small}
    - {policy: g-ans, domain: procedural-small}
    - {policy: fbe-rl, domain: procedural-small}
    - {policy: ans, domain: mp3d}
    - {policy: s-ans, domain: mp3d}
table2:
  policies: [fbe, fbe-rl, ans, s-ans, s-ans-fc, frontier, random, oracle]   # oracle: privileged, a reference row
  trained_on: procedural-small
  tests: [procedural-small/test, procedural-large/test, mp3d/test, s3dis/all]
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
# The paper's orderings, highest first, each judged on its tests; a learned policy is the network trained on
# table2.trained_on over all its training seeds, or POLICY@DOMAIN.
orderings:
  - {claim: "Table 2, in distribution", chain: [s-ans, ans, fbe-rl, fbe], tests: [procedural-small/test]}
  - claim: "Table 2, out of distribution"
    chain: [s-ans, ans, fbe]
    tests: [procedural-large/test, mp3d/test, s3dis/all]
  - claim: "the ablation"
    chain: [s-ans, e-ans, g-ans, ans]
    tests: [procedural-small/test, procedural-large/test, mp3d/test, s3dis/all]
  - {claim: "the appendix, trained on MP3D", chain: [s-ans@mp3d, ans@mp3d], tests: [mp3d/test]}
  - claim: "ours: the fully convolutional actor"
    chain: [s-ans-fc, s-ans]
    tests: [procedural-small/test, procedural-large/test, mp3d/test, s3dis/all]
# The report shows these benchmarks' results beside this one's, where they exist.
compare: [results/paper, results/paper-large]
