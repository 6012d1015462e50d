# A stage section, not a spec: the tutorial's SB3 PPO("CnnPolicy") on car_racing `pixels` with its
# hyperparameters (8 envs, n_steps 512, batch 256, 10 epochs, lr 3e-4, 200k steps), the expert of
# configs/expert_pixels.yaml and configs/dagger_pixels_expert.yaml.
plugin: ppo
policy: {plugin: cnn_actor_critic, observation: pixels}
total_timesteps: 200000
n_envs: 8
n_steps: 512
batch_size: 256
n_epochs: 10
learning_rate: 0.0003
torch_threads: 2   # measured: the CNN trains faster on 2 threads (ppo_bench)
checkpoint_every: 5
