# Regression seed: a linspace count beyond long's range (study_fuzz found
# 3.3e95 cast to long, undefined behaviour, now refused as a number).
base: paper.yaml
axes:
  - {key: contact.torsion.params.k_omega, linspace: [1, 3, 3.3e95]}
  - {key: t_end, logspace: [0, 400, 2]}
