# A value the world schema refuses (loss must be below 1): exit 2 naming this file's line:col, the axis
# and the run id, before anything runs.
name: bad_value
base: ../../../worlds/paper_three_robots.yaml
axes:
  comms.loss: [0.1, 1.5]
  seed: [1, 2]
