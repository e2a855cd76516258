# @package _global_
# Experiment 2: the 32 "I Spy" objects, 8 behaviors, 81 predicates; its protocols, its
# upstream sources and the classifier study.
defaults:
  - /classifier@protocol.exp2.classifier: linear_svm
  - /classifier@protocol.exp2_authors.classifier: linear_svm
  - /classifier@protocol.exp2_balanced.classifier: linear_svm_balanced
  - /classifier@protocol.exp2_authors_balanced.classifier: linear_svm_balanced
  - /classifier@protocol.exp2_splits.classifier: linear_svm
  - /classifier@fits.ispy32_linear.classifier: linear_svm
  - /classifier@fits.ispy32_linear_balanced.classifier: linear_svm_balanced
  - _self_

dataset:
  ispy32:
    path: data/raw  # the fetched upstream sources
    format: ispy32
    experiment: exp2
    # Times in seconds: column 3 of action_costs.txt (the paper's Figure 4). A `seconds:`
    # key under a behavior below overrides it (the authors' code used 22 for push and press).
    costs:
      file: perception_pomdp/data/ijcai2016/action_costs.txt
      column: 2
    # Preconditions (Figure 7): the state graph over (held, raised).
    initial_state: table
    behaviors:
      look: {from: table, to: table}
      press: {from: table, to: table}
      push: {from: table, to: table}
      grasp: {from: table, to: grasped}
      drop: {from: grasped, to: table}
      lift: {from: grasped, to: lifted}
      hold: {from: lifted, to: lifted}
      lower: {from: lifted, to: grasped}
    max_uses: 5
    # grasp/finger is in the data but not among the paper's 17 contexts.
    exclude_contexts: [grasp__finger]
    # The fixed split of the authors' code (object ids = oidx).
    split:
      explored: [10, 3, 27, 7, 18, 2, 20, 17, 5, 14, 8, 15, 1, 30, 29, 31]
      unexplored: [21, 24, 19, 23, 16, 0, 4, 9, 22, 28, 12, 25, 11, 6, 26, 13]
    # A predicate is known (test) with >= min_examples positive and negative labels in O_E (O_U).
    min_examples: 2
    # Behavior annotators are kept when their mean pairwise Cohen's kappa is >= this.
    min_annotator_kappa: 0.4
    # Lynott & Connell's modality norms (estimator norms), ingested as the table
    # modality_norms (every word of the file): each norm column is split equally among
    # the modalities it maps to, then normalised per word (the authors'
    # get_modalities_from_norms.py). The authors mapped Visual to color and fpfh, having
    # no fc7; fc7 (VGG16 features of a picture) is visual too, so Visual is split over
    # the three look modalities: look's share is the Visual share either way. A modality
    # no column maps to (grasp/finger) gets 0. A word listed twice (as adjective and as
    # noun: "faint") keeps its adjective row.
    modality_norms:
      file: object_exploration/data/lynott_modality_norms.csv
      modalities:
        AuditoryStrengthMean: [audio]
        HapticStrengthMean: [haptics]
        VisualStrengthMean: [color, fpfh, fc7]
    # One sentence per behavior on what it senses (estimators text and text+lex): the
    # embed stage writes the cosine of each word and each description (glove50: the mean
    # of the description's word vectors, stopwords left out; minilm: the sentence).
    descriptions:
      look: Look at the object with the camera, seeing its color, shape and size.
      grasp: Close the fingers around the object, feeling its width and how firmly it resists the grip.
      lift: Lift the object up off the table, feeling its weight through the arm.
      hold: Hold the lifted object still in the air, feeling its weight and hearing anything that moves inside it.
      lower: Lower the held object back down to the table, feeling its weight as it descends.
      drop: Drop the object onto the table and listen to the sound it makes when it lands.
      press: Press down on top of the object, feeling how much it gives way or pushes back.
      push: Push the object sideways across the table, feeling how it slides, rolls or tips over.

# The upstream sources of this dataset, each pinned at a commit; data/manifests/<name>.sha256
# lists the files taken from each and their checksums.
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

# The protocols on this dataset (stages contexts..report, one `<stage>@<name>` each).
protocol:
  exp2:
    kind: budget  # Exp 2: time budgets per object, preconditions, nested re-estimation
    dataset: ispy32
    # Time budgets per object in seconds: the paper's each behavior once, twice, three times
    # (null: computed by that rule from the behavior times), after the tight budgets where
    # one or two behaviors fit. Every behavior but look (0.8 s) takes 9.8 s or more and
    # needs grasp (22 s) first, but for push (20.3 s) and press (21.6 s): up to 20 s the only
    # policy is look five times (4 s) whatever the estimator.
    budgets: &sweep [5, 10, 20, 40, 60, 108, 212, 316]
    # The paper's budgets: the ablation variants, the adaptive rules, Figure 8 and the
    # claims use these; the other budgets get the fixed policies only.
    paper_budgets: &paper_budgets [108, 212, 316]
    repetitions: 100
    # Monte-Carlo walks sampled per policy choice.
    n_walks: 100
    # null: every test predicate; or a list of predicate names.
    predicates: null
    # Figure bands: ci (95% bootstrap interval of the mean over predicates) or spread
    # (the authors' error bar: the per-predicate std over repetitions, averaged).
    bands: ci
    # paper: the method as the paper writes it; authors: as the authors' code ran it
    # (src/guided_exploration/protocols/fidelity.py, docs/protocols.md, "Fidelity modes").
    fidelity: paper
    # The classifier fits its contexts and evaluate stages read: fits/<name>, the fit set
    # fits.<name> below (stage fits@<name>, shared with every protocol and the classifier
    # study that fit the same classifier on this split), or the dataset's name: its own.
    # A fit set whose classifier is not this protocol's is never read (it fits its own).
    fits: fits/ispy32_linear
    # The estimators it runs (null: estimator.names): the paper's, the priors that need no
    # annotators (norms, text, text+lex) and the authors' unpublished estimator ablations
    # (prior, lex_all), docs/beyond.md.
    estimators: [uniform, lex, ba, ba+lex, norms, text, text+lex, prior, lex_all, oracle, oracle_upper, random]
    # Test-time policies beside the fixed one (src/guided_exploration/beyond/adaptive.py); best_one
    # (one observation of the behavior worth most per second) is the baseline of the others.
    adaptive: [adaptive, adaptive_authors, best_one]
    # The authors' unpublished ablations (src/guided_exploration/beyond/ablations.py): each variant
    # re-samples the policies of `estimators` with every behavior 1 s (budgets rescaled) or
    # without the state graph; `estimator_rows` are compared with `reference` in the table.
    ablations:
      reference: lex
      estimators: [lex, ba]
      estimator_rows: [prior, lex_all]
      variants:
        uniform_costs: {uniform_costs: true}
        no_preconditions: {preconditions: false}
    # `-S profile=quick`: a reduced run for a quick look and the tests.
    profiles:
      quick: &quick {repetitions: 3, predicates: [heavy, red, empty, tall]}

  # Exp 2 as the authors' code ran it: the same stages, budgets and repetitions.
  exp2_authors:
    kind: budget
    dataset: ispy32
    budgets: [108, 212, 316]
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: authors
    fits: fits/ispy32_linear
    profiles: {quick: *quick}

  # Exp 2 again under the classifier the `classifiers` stage chose on O_E
  # (reports/exp2/classifiers.md): linear SVC with class_weight balanced.
  exp2_balanced:
    kind: budget
    dataset: ispy32
    budgets: *sweep
    paper_budgets: *paper_budgets
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    fits: fits/ispy32_linear_balanced
    profiles: {quick: *quick}

  # Exp 2 on repeated seeded O_E / O_U splits of the 32 objects (src/guided_exploration/protocols/splits.py):
  # every stage runs per split; each predicate is scored on every split where it is a test
  # predicate (>= 2 positive and >= 2 negative on that split's O_U) and averaged over them.
  # The paper's estimators with random and the oracles, at the paper's budgets and the tight
  # ones (5 and 10 s give the policies of 20 s: look five times). Sized for about 7 minutes on
  # 2 cores: its five stages took 768 CPU s for 4 splits, about 190 a split (contexts 43,
  # surrogate 12, policies 35, evaluate 100). 5 repetitions: the Monte-Carlo error
  # of a per-predicate mean is its std over repetitions (exp2: 0.023-0.061 kappa for the
  # paper's four) / sqrt(5) = 0.010-0.027, averaged again over the splits; beside the
  # 0.087-0.157 spread of the paired differences over predicates it widens the detectable
  # effect by at most 8% on one split, about 2.5% at the 3.3 splits a predicate averages
  # (docs/results.md, "Power: tight budgets and repeated splits").
  exp2_splits:
    kind: budget
    dataset: ispy32
    budgets: [20, 40, 60, 108, 212, 316]
    paper_budgets: *paper_budgets
    repetitions: 5
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    estimators: [uniform, lex, ba, ba+lex, oracle, oracle_upper, random]
    splits: {count: 4, seed: 0}
    fits: ispy32  # seeded splits: fits its own on each
    profiles:
      quick: {repetitions: 1, predicates: [heavy, red], splits: {count: 2, seed: 0}}

  # The authors' code path under the chosen classifier.
  exp2_authors_balanced:
    kind: budget
    dataset: ispy32
    budgets: [108, 212, 316]
    repetitions: 100
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: authors
    fits: fits/ispy32_linear_balanced
    profiles: {quick: *quick}

# The fit sets (stage fits@<name>, src/guided_exploration/protocols/budget/fits.py): the
# classifier fits of one classifier on this dataset's fixed split, made once for the
# protocols naming them (`fits: fits/<name>`) and the classifier study's candidates of the
# same classifier: every known predicate on O_E with all observations, the test predicates
# (`predicates`, null: all) on O_U with 1..5 observations; with `explored_nested` the
# nested counts on O_E too (the study's selection; off in the quick profile, where the study
# picks a few known predicates and fits them itself). The weight formula (fidelity) is
# applied where they are read, so exp2 and exp2_authors read one table.
fits:
  ispy32_linear:  # classifier: conf/classifier/linear_svm.yaml (exp2, exp2_authors)
    dataset: ispy32
    predicates: null
    explored_nested: true
    profiles: {quick: {predicates: [heavy, red, empty, tall], explored_nested: false}}
  ispy32_linear_balanced:  # conf/classifier/linear_svm_balanced.yaml (exp2_balanced, exp2_authors_balanced)
    dataset: ispy32
    predicates: null
    explored_nested: true
    profiles: {quick: {predicates: [heavy, red, empty, tall], explored_nested: false}}

# Beyond the paper on exp2 (stage `beyond`): adaptive vs fixed test-time policies, the
# priors' agreement with the annotations, the ablation table.
beyond:
  exp2:
    # The test-time rules' tests (src/guided_exploration/beyond/report.py), declared before any
    # result was read: per rule and estimator, the per-predicate kappa difference averaged
    # over `budgets`; Holm within each family (rule vs fixed: equivalence within +-margin;
    # adaptive rules vs best_one: greater). The margin, 0.05 kappa: under half of the 0.12
    # between never exploring (kappa 0) and exploring everything on these classifiers, and
    # above the 0.005-0.013 Monte-Carlo error of 100 repetitions.
    tests:
      margin: 0.05
      budgets: [108, 212, 316]
      estimators: [uniform, lex, ba, ba+lex]

# The Exp 2 classifier study (stage `classifiers`, src/guided_exploration/protocols/classifier_study.py):
# each candidate classifier (keys as conf/classifier/*.yaml) with each combination of
# context decisions, chosen on O_E's known predicates only (nested leave-one-object-out);
# the ceiling on O_U's test predicates (protocol.exp2.predicates) is reported, never used.
classifier_study:
  exp2:
    dataset: ispy32  # the dataset of protocol.exp2
    candidates:
      reference: {model: svc, kernel: linear, C: 1.0, scale: none, class_weight: null}
      linear_balanced: {model: svc, kernel: linear, C: 1.0, scale: none, class_weight: balanced}
      linear_std: {model: svc, kernel: linear, C: 1.0, scale: standard, class_weight: null}
      linear_std_balanced: {model: svc, kernel: linear, C: 1.0, scale: standard, class_weight: balanced}
      linear_std_balanced_C0p1: {model: svc, kernel: linear, C: 0.1, scale: standard, class_weight: balanced}
      rbf_std_balanced: {model: svc, kernel: rbf, C: 1.0, gamma: scale, scale: standard, class_weight: balanced}
      rbf_std_balanced_C10: {model: svc, kernel: rbf, C: 10.0, gamma: scale, scale: standard, class_weight: balanced}
      logreg_std_balanced: {model: logreg, C: 1.0, scale: standard, class_weight: balanced}
    # Candidates scored on their O_E context kappas only (no nested selection score, no
    # ceiling): logistic regression cannot use the kernel cache and its full study would
    # take about 20 minutes on 2 cores.
    context_only: [logreg_std_balanced]
    combines:
      eq1: {combine: eq1}
      power2: {combine: power, combine_param: 2}
      power4: {combine: power, combine_param: 4}
      threshold0p2: {combine: threshold, combine_param: 0.2}
      threshold0p4: {combine: threshold, combine_param: 0.4}
      top1: {combine: top, combine_param: 1}
      top3: {combine: top, combine_param: 3}
    # null: every known predicate of O_E.
    known: null
