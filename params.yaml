sources:
  perception_classifiers:
    repository: thomason-jesse/perception_classifiers
    commit: 15321f73b571daf5fb1d6091870116f04d3ccb08
  object_exploration:
    repository: thomason-jesse/object_exploration
    commit: 20ff1c4575ab271602e70b076889c5f79bd53dfa
  perception_pomdp:
    repository: shiqizhang6/perception_pomdp
    commit: 1caf4093fef1b3834f5417bfca91af8585dc2d91
protocol:
  exp2:
    classifier:
      kernel: linear
      C: 1.0
      gamma: scale
    kind: budget
    dataset: ispy32
    budgets:
    - 5
    - 10
    - 20
    - 40
    - 60
    - 108
    - 212
    - 316
    paper_budgets:
    - 108
    - 212
    - 316
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    fits: fits/ispy32_linear
    estimators:
    - uniform
    - lex
    - ba
    - ba+lex
    - norms
    - text
    - text+lex
    - prior
    - lex_all
    - oracle
    - oracle_upper
    - random
    adaptive:
    - adaptive
    - adaptive_authors
    - best_one
    ablations:
      reference: lex
      estimators:
      - lex
      - ba
      estimator_rows:
      - prior
      - lex_all
      variants:
        uniform_costs:
          uniform_costs: true
        no_preconditions:
          preconditions: false
    profiles:
      quick:
        repetitions: 3
        predicates:
        - heavy
        - red
        - empty
        - tall
  exp2_authors:
    classifier:
      kernel: linear
      C: 1.0
      gamma: scale
    kind: budget
    dataset: ispy32
    budgets:
    - 108
    - 212
    - 316
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: authors
    fits: fits/ispy32_linear
    profiles:
      quick:
        repetitions: 3
        predicates:
        - heavy
        - red
        - empty
        - tall
  exp2_balanced:
    classifier:
      model: svc
      kernel: linear
      C: 1.0
      gamma: scale
      scale: none
      class_weight: balanced
      combine: eq1
      combine_param: null
    kind: budget
    dataset: ispy32
    budgets:
    - 5
    - 10
    - 20
    - 40
    - 60
    - 108
    - 212
    - 316
    paper_budgets:
    - 108
    - 212
    - 316
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    fits: fits/ispy32_linear_balanced
    profiles:
      quick:
        repetitions: 3
        predicates:
        - heavy
        - red
        - empty
        - tall
  exp2_authors_balanced:
    classifier:
      model: svc
      kernel: linear
      C: 1.0
      gamma: scale
      scale: none
      class_weight: balanced
      combine: eq1
      combine_param: null
    kind: budget
    dataset: ispy32
    budgets:
    - 108
    - 212
    - 316
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: authors
    fits: fits/ispy32_linear_balanced
    profiles:
      quick:
        repetitions: 3
        predicates:
        - heavy
        - red
        - empty
        - tall
  exp2_splits:
    classifier:
      kernel: linear
      C: 1.0
      gamma: scale
    kind: budget
    dataset: ispy32
    budgets:
    - 20
    - 40
    - 60
    - 108
    - 212
    - 316
    paper_budgets:
    - 108
    - 212
    - 316
    repetitions: 5
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    estimators:
    - uniform
    - lex
    - ba
    - ba+lex
    - oracle
    - oracle_upper
    - random
    splits:
      count: 4
      seed: 0
    fits: ispy32
    profiles:
      quick:
        repetitions: 1
        predicates:
        - heavy
        - red
        splits:
          count: 2
          seed: 0
  exp1:
    classifier:
      kernel: rbf
      C: 1.0
      gamma: scale
    kind: count
    dataset: icra2014
    repetitions: 75
    n_explored: 12
    explored_sampling: stratified
    behavior_counts: null
    k: 7
    predicates: null
    kappa_threshold: 0.95
    bands: ci
    figure3_embeddings: null
    fits: icra2014
    profiles:
      quick:
        repetitions: 3
  exp1_random:
    classifier:
      kernel: rbf
      C: 1.0
      gamma: scale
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
      quick:
        repetitions: 3
classifier_study:
  exp2:
    dataset: ispy32
    candidates:
      reference:
        model: svc
        kernel: linear
        C: 1.0
        scale: none
        class_weight: null
      linear_balanced:
        model: svc
        kernel: linear
        C: 1.0
        scale: none
        class_weight: balanced
      linear_std:
        model: svc
        kernel: linear
        C: 1.0
        scale: standard
        class_weight: null
      linear_std_balanced:
        model: svc
        kernel: linear
        C: 1.0
        scale: standard
        class_weight: balanced
      linear_std_balanced_C0p1:
        model: svc
        kernel: linear
        C: 0.1
        scale: standard
        class_weight: balanced
      rbf_std_balanced:
        model: svc
        kernel: rbf
        C: 1.0
        gamma: scale
        scale: standard
        class_weight: balanced
      rbf_std_balanced_C10:
        model: svc
        kernel: rbf
        C: 10.0
        gamma: scale
        scale: standard
        class_weight: balanced
      logreg_std_balanced:
        model: logreg
        C: 1.0
        scale: standard
        class_weight: balanced
    context_only:
    - logreg_std_balanced
    combines:
      eq1:
        combine: eq1
      power2:
        combine: power
        combine_param: 2
      power4:
        combine: power
        combine_param: 4
      threshold0p2:
        combine: threshold
        combine_param: 0.2
      threshold0p4:
        combine: threshold
        combine_param: 0.4
      top1:
        combine: top
        combine_param: 1
      top3:
        combine: top
        combine_param: 3
    known: null
fits:
  ispy32_linear:
    classifier:
      kernel: linear
      C: 1.0
      gamma: scale
    dataset: ispy32
    predicates: null
    explored_nested: true
    profiles:
      quick:
        predicates:
        - heavy
        - red
        - empty
        - tall
        explored_nested: false
  ispy32_linear_balanced:
    classifier:
      model: svc
      kernel: linear
      C: 1.0
      gamma: scale
      scale: none
      class_weight: balanced
      combine: eq1
      combine_param: null
    dataset: ispy32
    predicates: null
    explored_nested: true
    profiles:
      quick:
        predicates:
        - heavy
        - red
        - empty
        - tall
        explored_nested: false
beyond:
  exp2:
    tests:
      margin: 0.05
      budgets:
      - 108
      - 212
      - 316
      estimators:
      - uniform
      - lex
      - ba
      - ba+lex
synthesize: {}
seed: 0
profile: paper
dataset:
  ispy32:
    path: data/raw
    format: ispy32
    experiment: exp2
    costs:
      file: perception_pomdp/data/ijcai2016/action_costs.txt
      column: 2
    initial_state: table
    behaviors:
      look:
        from: table
        to: table
      press:
        from: table
        to: table
      push:
        from: table
        to: table
      grasp:
        from: table
        to: grasped
      drop:
        from: grasped
        to: table
      lift:
        from: grasped
        to: lifted
      hold:
        from: lifted
        to: lifted
      lower:
        from: lifted
        to: grasped
    max_uses: 5
    exclude_contexts:
    - grasp__finger
    split:
      explored:
      - 10
      - 3
      - 27
      - 7
      - 18
      - 2
      - 20
      - 17
      - 5
      - 14
      - 8
      - 15
      - 1
      - 30
      - 29
      - 31
      unexplored:
      - 21
      - 24
      - 19
      - 23
      - 16
      - 0
      - 4
      - 9
      - 22
      - 28
      - 12
      - 25
      - 11
      - 6
      - 26
      - 13
    min_examples: 2
    min_annotator_kappa: 0.4
    modality_norms:
      file: object_exploration/data/lynott_modality_norms.csv
      modalities:
        AuditoryStrengthMean:
        - audio
        HapticStrengthMean:
        - haptics
        VisualStrengthMean:
        - color
        - fpfh
        - fc7
    descriptions:
      look: Look at the object with the camera, seeing its color, shape and size.
      grasp: Close the fingers around the object, feeling its width and how firmly
        it resists the grip.
      lift: Lift the object up off the table, feeling its weight through the arm.
      hold: Hold the lifted object still in the air, feeling its weight and hearing
        anything that moves inside it.
      lower: Lower the held object back down to the table, feeling its weight as it
        descends.
      drop: Drop the object onto the table and listen to the sound it makes when it
        lands.
      press: Press down on top of the object, feeling how much it gives way or pushes
        back.
      push: Push the object sideways across the table, feeling how it slides, rolls
        or tips over.
  icra2014:
    path: data/raw
    format: icra2014
    experiment: exp1
    behaviors:
      look:
        seconds: 1.0
      grasp:
        seconds: 1.0
      hold:
        seconds: 1.0
        paper_name: lower
      lift_slow:
        seconds: 1.0
        paper_name: lift
      shake:
        seconds: 1.0
      high_velocity_shake:
        seconds: 1.0
        paper_name: shake-fast
      low_drop:
        seconds: 1.0
        paper_name: drop
      tap:
        seconds: 1.0
      poke:
        seconds: 1.0
      push:
        seconds: 1.0
      crush:
        seconds: 1.0
        paper_name: press
    max_uses: 1
    exclude_contexts: []
    predicate_types:
      weight:
      - light
      - medium
      - heavy
      color:
      - brown
      - green
      - blue
      contents:
      - glass
      - rice
      - beans
      - screws
    min_examples: 2
embedding:
  backend: glove50
estimator:
  names:
  - uniform
  - lex
  - ba
  - ba+lex
  - oracle
  - oracle_upper
  - random
  k: 3
  epsilon: 0.001
  value: paper
analysis:
  alpha: 0.05
  power: 0.8
  confidence: 0.95
  claims:
  - id: ba_vs_uniform
    text: ba beats uniform
    kind: budget
    family: paper
    a: ba
    b: uniform
    direction: greater
    levels:
    - 108
    - 212
    - 316
    metric: primary
    margin: 0.05
  - id: ba+lex_vs_uniform
    text: ba+lex beats uniform
    kind: budget
    family: paper
    a: ba+lex
    b: uniform
    direction: greater
    levels:
    - 108
    - 212
    - 316
    metric: primary
    margin: 0.05
  - id: ba+lex_vs_ba
    text: ba+lex beats ba (word embeddings add to the annotations)
    kind: budget
    family: paper
    a: ba+lex
    b: ba
    direction: greater
    levels:
    - 108
    - 212
    - 316
    metric: primary
    margin: 0.05
  - id: ba+lex_vs_lex
    text: ba+lex beats lex (the annotations add to the word embeddings)
    kind: budget
    family: paper
    a: ba+lex
    b: lex
    direction: greater
    levels:
    - 108
    - 212
    - 316
    metric: primary
    margin: 0.05
  - id: lex_vs_uniform
    text: lex alone does not beat uniform
    kind: budget
    family: paper
    a: lex
    b: uniform
    direction: equivalent
    levels:
    - 108
    - 212
    - 316
    metric: primary
    margin: 0.05
  - id: lex_vs_random
    text: guided exploration (lex) beats random behaviors
    kind: count
    family: paper
    a: lex
    b: random
    direction: greater
    levels:
    - 1
    - 2
    - 3
    - 4
    - 5
    - 6
    - 7
    - 8
    - 9
    - 10
    metric: primary
    margin: 0.05
controls:
  seed: 0
  background:
    n_objects: 32
    n_predicates: 8
    trials: 1
    dimension: 4
    n_factors: 8
    noise: 1.0
  words: 8
  neighbours: 3
  planted_behaviors:
  - press
  - push
  planted_dimension: 1
  marks:
    marked: 0.95
    other: 0.02
    random: 0.4
  strength: 4.0
  replicates:
    positive: 3
    'null': 12
  estimators:
  - uniform
  - lex
  - ba
  - ba+lex
  - random
  budgets:
  - 22
  - 44
  repetitions: 2
  n_walks: 100
  classifier:
    kernel: linear
    C: 1.0
    gamma: scale
  curve:
    strengths:
    - 0.0
    - 1.0
    - 2.0
    - 3.0
    - 4.0
    seeds: 5
  profiles:
    quick:
      replicates:
        positive: 2
        'null': 2
      curve:
        strengths:
        - 0.0
        - 4.0
        seeds: 1
      repetitions: 1
      n_walks: 40
