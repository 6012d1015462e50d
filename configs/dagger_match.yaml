# configs/dagger_best.yaml with a teacher whose braking the camera can see: the same study and
# DAgger settings, with the scripted expert's top speed capped at 90 m/s (car_racing_pilot's
# v_max, 100 by default) everywhere it acts: the expert evaluation, the demonstrations, the shift
# diagnostic's labels and DAgger's labels.
#
# Why: the pixel student sees ~37 m ahead (at full zoom the car sits at canvas row 599 of 800 and
# a metre is 16.2 px), the privileged expert reads the track ~70 m ahead. From 100 m/s the expert
# brakes for a sharp corner 39-45 m before it (its braking distance at a_brake 125 plus the 5.5 m
# margin), i.e. before the corner is in the frame: the student is taught to brake on a cue it
# cannot see, and dagger_best.yaml's misses were crashes on a few such corners (track 1000033 on
# several seeds, docs/results.md). From 90 m/s the same braking starts 31-37 m before the corner,
# inside the frame. The teacher loses 1.7 points (934.0 instead of 935.7 on the 50 held-out
# tracks, laps in 660 steps instead of 643), still above the bar of 930.
#
# Measured 2026-12-24 (docs/results.md), seeds 0-4: 933.3 / 932.8 / 931.8 / 933.2 / 933.6
# (100 / 100 / 98 / 100 / 100 % laps; >= 930 with >= 95 % laps on 5 of 5 seeds) against
# dagger_best.yaml's 913.0 / 932.5 / 934.4 / 913.5 / 934.1 (88 / 98 / 100 / 84 / 100 %); 16-17 min
# a seed on an idle 2-core AMD EPYC.
include: dagger_best.yaml
experiment: dagger_match
description: CarRacing imitation study with a teacher the camera can follow - dagger_best.yaml with the expert's top speed capped at 90 m/s
eval_expert: {policy: {v_max: 90}}
demos: {policy: {v_max: 90}}
shift_bc: {expert: {v_max: 90}}
dagger: {expert: {v_max: 90}}
