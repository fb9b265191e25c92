# HPSO search ranges [low, high] of controller types the paper does not have, keyed like
# table_a1_ranges.yaml and cascade_ranges.yaml: controller type -> stage -> config field, with
# every stage a tuning can search (heading, depth, cascade_depth, cascade_pitch). The paper's
# three types take their ranges from Table A1 and cascade_ranges.yaml and never appear here.
source: >-
  This project, not the paper: one entry per controller type added to
  auv_control_node.registry beyond the paper's SIFOFLC, FOPID and T-S FLC, each range with its
  reason in the note.
note: >-
  No type beyond the paper's is registered yet.
