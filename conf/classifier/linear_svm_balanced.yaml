# @package classifier
# The Exp 2 classifier study's choice (stage `classifiers`, reports/exp2/classifiers.md):
# linear SVC, C = 1, unscaled features, class_weight balanced, Eq. 1's weighted vote.
model: svc
kernel: linear
C: 1.0
gamma: scale
scale: none
class_weight: balanced
combine: eq1
combine_param: null
