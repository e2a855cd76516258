# make bench-scale (benchmarks/scale.py): the cost curve of the Exp 2 protocol on
# feature-level synthetic datasets (guided_exploration.synthetic.features).
seed: 0
# Each axis: the sizes it runs and the other size, fixed (32 x 80 lies on both: 7 points).
axes:
  objects: {sizes: [32, 64, 128, 256], n_predicates: 80}
  predicates: {sizes: [80, 160, 320, 640], n_objects: 32}
# The protocol evaluates every n-th test predicate (2 of 80, 16 of 640): the nested
# leave-one-object-out evaluator fits O(|O_U|^2) classifiers of O(|O_U|) observations per
# test predicate and context, so all 80 at 256 objects would take hours here. Every
# predicate is still known (reliability weights on O_E, lex's neighbours, A(p,b)).
evaluate_every: 40
# The generator: observations per object and context (ispy32 has 5), feature dimension.
generator: {trials: 1, dimension: 8, n_factors: 8}
# Over params.yaml's protocol.exp2 (its classifier, n_walks, fidelity) and
# estimator section: the paper's estimators (estimators null: estimator.names), no
# adaptive test-time policies, no ablation variants.
# The paper's budgets (exp2 also sweeps 5-60 s: the cost curve stays comparable across releases).
protocol: {repetitions: 2, budgets: [108, 212, 316], paper_budgets: null, estimators: null, adaptive: [], ablations: null}
# The largest point again on a dask.distributed LocalCluster (joblib's dask backend).
dask: {workers: 2, threads_per_worker: 1}
# A point whose sampled peak memory (MiB, RSS of its process tree) exceeds this fails the run.
memory_ceiling_mib: 4096
# The growth exponents that must not be exceeded (slope of log cost against log size).
targets: {objects: 2.0, predicates: 1.0}
sample_seconds: 0.05
