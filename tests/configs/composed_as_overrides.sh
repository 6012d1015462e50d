#!/bin/sh
# The composed studies (docs/specs.md) resolve exactly to configs/dagger.yaml with their
# differences written out as command-line overrides, and the experts' shared stage sections
# (configs/parts/ppo_*.yaml) hold exactly the hyperparameters written here.
#   composed_as_overrides.sh RUNNER CONFIG_DIR
set -eu
runner=$1
configs=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0

# same NAME SPEC [OVERRIDES...]: NAME's resolved spec equals SPEC's with the overrides.
same() {
  name=$1
  spec=$2
  shift 2
  "$runner" validate "$configs/$name.yaml" --print >"$tmp/composed" 2>"$tmp/err" || { cat "$tmp/err"; status=1; return; }
  "$runner" validate "$configs/$spec.yaml" "$@" --print >"$tmp/written" 2>"$tmp/err" || { cat "$tmp/err"; status=1; return; }
  if cmp -s "$tmp/composed" "$tmp/written"; then
    echo "$name: as documented"
  else
    echo "$name: resolves differently from $spec.yaml with its documented differences:"
    diff -u "$tmp/written" "$tmp/composed" || true
    status=1
  fi
}

ppo_state='plugin: ppo, policy: {plugin: mlp_actor_critic, observation: state, pi_layers: [128, 128], vf_layers: [128, 128], log_std_init: -1.0, normalize_observations: true}, total_timesteps: 2200000, n_envs: 16, n_steps: 256, batch_size: 512, n_epochs: 10, learning_rate: 0.0003, lr_schedule: linear, normalize_reward: true, torch_threads: 1, checkpoint_every: 10'
ppo_pixels='plugin: ppo, policy: {plugin: cnn_actor_critic, observation: pixels}, total_timesteps: 200000, n_envs: 8, n_steps: 512, batch_size: 256, n_epochs: 10, learning_rate: 0.0003, torch_threads: 2, checkpoint_every: 5'
ckpt='"@train_expert/policy"'

same dagger_ppo_expert dagger experiment=dagger_ppo_expert \
  "description=CarRacing imitation study - PPO privileged expert, BC, DAgger, shift diagnostic" \
  "stages=[train_expert, eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger, report]" \
  "train_expert={cache: true, $ppo_state}" \
  "~eval_expert.policy" "eval_expert.checkpoint=$ckpt" "~demos.policy" "demos.checkpoint=$ckpt" \
  "~shift_bc.expert" "shift_bc.expert_checkpoint=$ckpt" "~dagger.expert" "dagger.expert_checkpoint=$ckpt"

same dagger_pixels_expert dagger experiment=dagger_pixels_expert \
  "description=CarRacing imitation study with the tutorial's pixel PPO expert" \
  "stages=[train_expert, eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger]" "~report" \
  "train_expert={cache: true, $ppo_pixels}" \
  "~eval_expert.policy" "eval_expert.checkpoint=$ckpt" "~demos.policy" "demos.checkpoint=$ckpt" \
  "~shift_bc.expert" "shift_bc.expert_checkpoint=$ckpt" "~dagger.expert" "dagger.expert_checkpoint=$ckpt"

same dagger_best dagger experiment=dagger_best \
  "description=CarRacing imitation study tuned for the student to match its teacher - 8 DAgger rounds, decaying learning rate, round chosen on validation tracks" \
  dagger.rounds=8 dagger.seeds=2000000:2000080 dagger.lr_decay=0.8 dagger.select_seeds=4000000:4000010

same dagger_match dagger_best experiment=dagger_match \
  "description=CarRacing imitation study with a teacher the camera can follow - dagger_best.yaml with the expert's top speed capped at 90 m/s" \
  eval_expert.policy.v_max=90 demos.policy.v_max=90 shift_bc.expert.v_max=90 dagger.expert.v_max=90

same expert_state expert_state "train={$ppo_state}" train.total_timesteps=6600000
same expert_pixels expert_pixels "train={$ppo_pixels}"
exit $status
