# No execution: the run ends with the validated plan (executor "none" in the result rows).
defaults:
  - base_none
