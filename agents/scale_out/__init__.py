"""Beyond one machine: hyperparameter sweeps on Optuna (``sweep``, its search space ``search_space``, the study
storage ``studies``: a journal file on one machine, PostgreSQL across machines) and the benchmark's tasks on a Ray
cluster (``ray_cluster``: ``aarb bench --ray``)."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "search_space": ["SearchSpace", "decode", "encode", "load_space", "parse_space"],
    "sweep": ["export", "pooled_score", "status_table"],
    "ray_cluster": ["ClusterError", "RayCluster", "check_reachable"],
})
