# The paper scenario with Table I's k_omega taken literally: 100 N m/rad
# (docs/model.md §3). The strain locks the fingertips to the object.
base: paper.yaml
set:
  contact.torsion.params.k_omega_scaling: literal   # k_omega = 100 N m/rad
