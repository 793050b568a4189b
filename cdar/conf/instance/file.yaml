# A cdar-instance/1 file: `instance=file instance.path=FILE`; a bare name such as
# `fig2_left` is looked up in the package's named instances (cdar/instances/).
defaults:
  - base_file

path: ???
