"""``aarb bench``: the benchmark file (agents to train, baselines to tune, the suite), its trainings, the tuning and
the evaluation (on one machine or a Ray cluster), the report, and a benchmark's progress read from its directory."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "benchmark": [
        "AgentTraining", "Benchmark", "DEFAULT_BENCHMARK", "check_selections", "load_benchmark", "main_args",
        "policy_specs", "resolved_dict", "run_benchmark", "train_task", "tune_baselines", "write_benchmark_report",
    ],
    "status": ["bench_status"],
})
