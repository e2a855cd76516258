# @package classifier
# The context classifiers G_{p,c} of Exp 2: sklearn SVC, linear kernel, C = 1, no scaling.
kernel: linear
C: 1.0
gamma: scale
