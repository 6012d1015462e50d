# Not a spec: what turns configs/dagger.yaml into a study with a trained expert. Included after
# dagger.yaml; the including spec adds the `train_expert` section (the expert's training). The
# expert's checkpoint replaces the scripted `car_racing_pilot` wherever it drives or labels
# (`policy: null` / `expert: null` drop dagger.yaml's scripted expert).
stages: [train_expert, eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger, report]
eval_expert: {policy: null, checkpoint: "@train_expert/policy"}
demos: {policy: null, checkpoint: "@train_expert/policy"}
shift_bc: {expert: null, expert_checkpoint: "@train_expert/policy"}
dagger: {expert: null, expert_checkpoint: "@train_expert/policy"}
