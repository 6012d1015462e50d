# Every policy scored on the same held-out seeds (run.sh's EVAL_EPISODES sets the end).
plugin: evaluator
seeds: "1000000:1000020"
