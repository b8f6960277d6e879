"""Experiment configs: the YAML files a user writes and the shipped ones, read with ``base:`` inheritance and
command-line overrides (``files``, ``shipped``), every mapping read with errors that name the file and key
(``reader``), and validated into typed objects (``experiment``)."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "experiment": ["AlgoConfig", "EvalConfig", "ExperimentConfig", "PolicyConfig", "SB3_GAMMA", "load", "parse"],
    "files": ["apply_overrides", "deep_merge", "read_config", "read_yaml", "set_key_path"],
    "reader": ["Reader"],
    "shipped": [
        "default_benchmark", "description", "is_base", "resolve", "resolve_space", "shipped_dir", "shipped_names",
    ],
})
