# Proposed (eq. 2): every motor CPG is entrained by the mean of all M = 18 sensory RBF activations.
name: proposed
routing: all
