# The paper's controller without u_alpha: what the torsional fingertip
# control adds (q_i3 is left to the contact).
base: paper.yaml
set:
  controller: {plugin: paper-no-torsion}
