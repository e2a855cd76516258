# @package _global_
# Experiment 1: 36 containers (Sinapov et al. 2014), 11 behaviors, 10 predicates; its
# protocols and upstream source.
defaults:
  - /classifier@protocol.exp1.classifier: rbf_svm
  - /classifier@protocol.exp1_random.classifier: rbf_svm
  - _self_

dataset:
  icra2014:
    path: data/raw  # the fetched upstream sources
    format: icra2014
    experiment: exp1
    # Equal costs and no preconditions; the dataset's names, with the paper's beside them.
    behaviors:
      look: {seconds: 1.0}
      grasp: {seconds: 1.0}
      hold: {seconds: 1.0, paper_name: lower}
      lift_slow: {seconds: 1.0, paper_name: lift}
      shake: {seconds: 1.0}
      high_velocity_shake: {seconds: 1.0, paper_name: shake-fast}
      low_drop: {seconds: 1.0, paper_name: drop}
      tap: {seconds: 1.0}
      poke: {seconds: 1.0}
      push: {seconds: 1.0}
      crush: {seconds: 1.0, paper_name: press}
    max_uses: 1
    exclude_contexts: []
    # The predicates are the words of the object names (colors are brown/green/blue).
    predicate_types:
      weight: [light, medium, heavy]
      color: [brown, green, blue]
      contents: [glass, rice, beans, screws]
    min_examples: 2

sources:
  perception_pomdp:
    repository: shiqizhang6/perception_pomdp
    commit: 1caf4093fef1b3834f5417bfca91af8585dc2d91

protocol:
  exp1:
    kind: count  # Exp 1: N distinct behaviors, equal costs, no preconditions
    dataset: icra2014
    repetitions: 75
    # Objects explored per run (they give the known predicates' weights and train q).
    n_explored: 12
    # stratified: redraw a run's explored objects until every held-out word has >= 2
    # positives and >= 2 negatives among them; random: the first draw, whatever it holds.
    explored_sampling: stratified
    # N = 1..|B| when null.
    behavior_counts: null
    # Eq. 3's k for this experiment.
    k: 7
    predicates: null
    kappa_threshold: 0.95
    bands: ci
    # Figure 3: lex with other embeddings too, e.g.
    #   -S 'protocol.exp1.figure3_embeddings={minilm: {backend: minilm, device: cpu}}'
    # (the minilm extra; a backend not installed is skipped). Off by default: the committed
    # results are what `make repro`'s install produces.
    figure3_embeddings: null
    fits: icra2014  # explored objects drawn per run: it fits its own (docs/speed.md)
    profiles:
      quick: {repetitions: 3}

  # Exp 1 with the explored objects drawn as they fall: some runs then hold fewer than 2
  # positives of the held-out word (counted in its report).
  exp1_random:
    kind: count
    dataset: icra2014
    repetitions: 75
    n_explored: 12
    explored_sampling: random
    behavior_counts: null
    k: 7
    predicates: null
    kappa_threshold: 0.95
    bands: ci
    figure3_embeddings: null
    fits: icra2014
    profiles:
      quick: {repetitions: 3}
