"""Shipped configs by name (they travel in the wheel as the package aarb_configs), and the clear error when a
foreign package named 'baselines' shadows ours."""

from importlib.machinery import ModuleSpec
from pathlib import Path

import pytest

import agents
from agents import cli
from agents.config import shipped
from agents.config.experiment import ConfigError

REPO_CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def test_every_file_of_configs_is_shipped_under_its_name():
    assert shipped.shipped_names() == sorted(p.stem for p in REPO_CONFIGS.glob("*.yaml"))
    assert shipped.default_benchmark().read_text() == (REPO_CONFIGS / "benchmark.yaml").read_text()


def test_a_name_resolves_to_the_shipped_file_and_an_existing_path_wins(tmp_path, monkeypatch):
    assert shipped.resolve("ppo_bump").read_text() == (REPO_CONFIGS / "ppo_bump.yaml").read_text()
    assert shipped.resolve("ppo_bump.yaml") == shipped.resolve("ppo_bump")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ppo_bump.yaml").write_text("mine: true\n")
    assert shipped.resolve("ppo_bump.yaml") == Path("ppo_bump.yaml")  # a file here wins over the shipped one
    with pytest.raises(ConfigError, match=r"nosuch: no such config file, and no shipped config of that name; "
                                          r"shipped: \['base_ppo', 'benchmark', 'benchmark_ablation', "
                                          r"'benchmark_learned', "
                                          r"'benchmark_robust', 'benchmark_seeds10', 'dagger_preview_hands_off'"):
        shipped.resolve("nosuch")
    with pytest.raises(ConfigError, match="no such benchmark file"):
        shipped.resolve("some/dir/benchmark.yaml", "benchmark")  # a path is never taken for a name


@pytest.mark.integration
def test_aarb_configs_lists_names_with_their_descriptions(capsys):
    assert cli.main(["configs"]) == 0
    out = capsys.readouterr().out
    for name in shipped.shipped_names():
        assert name in out
    assert "PPO on the mixed distribution, lane-keeping driver in the loop." in out


@pytest.mark.integration
def test_train_and_bench_name_a_missing_config_clearly(capsys):
    assert cli.main(["train", "ppo_moon"]) == 2
    assert "ppo_moon: no such config file, and no shipped config of that name" in capsys.readouterr().err
    assert cli.main(["bench", "moon"]) == 2
    assert "moon: no such benchmark file" in capsys.readouterr().err


@pytest.mark.integration
def test_a_foreign_baselines_package_fails_clearly(tmp_path, monkeypatch, capsys):
    """OpenAI Baselines installs a top-level package 'baselines' too (its __init__.py is empty)."""
    foreign = tmp_path / "baselines"
    foreign.mkdir()
    (foreign / "__init__.py").write_text("")
    spec = ModuleSpec("baselines", None, origin=str(foreign / "__init__.py"))
    monkeypatch.setattr(agents, "find_spec", lambda name: spec)
    with pytest.raises(ImportError, match=r"is not aarb-gym's controllers \(OpenAI Baselines"):
        agents.check_baselines_package()
    assert cli.main(["configs"]) == 2
    assert "aarb: error: the 'baselines' package found at" in capsys.readouterr().err
    monkeypatch.undo()
    agents.check_baselines_package()  # ours passes
