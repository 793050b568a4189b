# A plan made elsewhere: `planner=file plan.path=FILE` reads a cdar-plan/1 file (relative paths
# from the working directory); it must be valid for the instance, else the job is refused.
defaults:
  - base_file

path: ${plan.path}
time_limit: 300.0
max_nodes: null
