# @package classifier
# An RBF SVC (the classifier of Exp 1), C = 1, gamma as sklearn's 'scale'.
kernel: rbf
C: 1.0
gamma: scale
