# No execution: the run ends with the validated plan.
defaults:
  - base_none

name: none
