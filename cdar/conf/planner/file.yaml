# A plan made elsewhere: `planner=file plan.path=FILE` reads a cdar-plan/1 file (relative paths
# from the working directory); it must be valid for the instance, else the job is refused.
# Keys and defaults: the constructor of cdar.planners.file.FilePlanner.
defaults:
  - base_file

path: ${plan.path}
