# USES EXTERNAL SENSING: the paper's control structure on the true object
# pose and yaw (what sensing would buy); K_vx lowered to 20 N s/m, with ramps.
base: paper-ramps.yaml
set:
  controller: {plugin: oracle}
