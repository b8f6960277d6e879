"""The documentation's pages generated from the code (run by mkdocs-gen-files when the site builds; see mkdocs.yml):
one page per registered env ID (``envs/<Name>.md``) and their index, the vehicle parameter tables
(``physics/vehicles.md``), the command line (``reference/cli.md``). Each page is built from the same objects the
package uses, so it cannot drift from them: the spaces from an env instance, the observation table from
``OBSERVATION_SCALES`` and the simulator's units, the rewards from ``aarb_env.episode.rewards``, the arguments from
``EnvConfig``'s fields and their docstrings, the versions from ``aarb_env.registration``."""

from __future__ import annotations

import argparse
import dataclasses

import gymnasium

import aarb_env
from aarb_env.analysis.vehicle_figures import attribute_docs
from aarb_env.episode import config as config_module
from aarb_env.episode.config import DEFAULT_OBSERVATION, OBSERVATION_SCALES, PREVIEW_POINTS, PREVIEW_SCALE_M, EnvConfig
from aarb_env.episode.rewards import PRESETS, TERM_BOUNDS, TERMS
from aarb_env.episode.termination import LANE_LIMIT_M, ROLL_LIMIT_RAD
from aarb_env.physics.plant import UNITS
from aarb_env.physics.scenarios import describe, make_scenario
from aarb_env.registration import DESCRIPTIONS, ENV_IDS, VERSION_HISTORY

EXTRA_UNITS = {"steering_wheel_angle": "rad", "steering_wheel_rate": "rad/s", "steering_wheel_torque": "N m",
               "yaw_rate_ref": "rad/s", "yaw_rate_error": "rad/s", "yaw_rate_error_integral": "rad",
               "lateral_deviation": "m", "heading": "rad", "roll_torque": "N m", "previous_action": "-",
               "lateral_acceleration": "m/s^2", "lateral_acceleration_sensor": "m/s^2"}
"""Units of the observable signals the plant's ``UNITS`` does not hold (the driver's, the lane's, the env's)."""


def page_name(env_id: str) -> str:
    """``AARB/Bump-v2`` -> ``Bump-v2`` (the page's file stem)."""
    return env_id.split("/", 1)[1]


def _unit(name: str) -> str:
    return UNITS.get(name) or EXTRA_UNITS.get(name, "?")


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _default(f: dataclasses.Field, overrides: dict):
    if f.name in overrides:
        return overrides[f.name]
    return f.default_factory() if f.default is dataclasses.MISSING else f.default


def env_page(env_id: str) -> str:
    """The Markdown page of one registered ID."""
    name = page_name(env_id).rsplit("-v", 1)[0]
    kwargs = ENV_IDS[env_id]
    env = gymnasium.make(env_id)
    base = env.unwrapped
    config: EnvConfig = base.config
    scenario = make_scenario(config.scenario)
    text, section = DESCRIPTIONS[name]
    cost = base.fleet.cost
    steps = round(scenario.duration_s * config.control_hz)
    lines = [f"# {env_id}", "", f"{text[0].upper()}{text[1:]}"
             + (f" (thesis section {section})." if section else " (a scenario of the benchmark; not in the thesis)."),
             "", "| spec | value |", "|---|---|",
             f"| Action space | `{env.action_space}` |",
             f"| Observation space | `{env.observation_space}` |",
             f"| Default driver | `{kwargs['driver']}` |",
             f"| Episode | {scenario.duration_s:g} s ({steps} steps of {1000.0 / config.control_hz:g} ms) |",
             f"| Import | `gymnasium.make(\"{env_id}\")` after `import aarb_env`; "
             f"`gymnasium.make_vec(\"{env_id}\", num_envs=N, vectorization_mode=\"vector_entry_point\")` |",
             "", "## Description", "",
             f"The scenario `{config.scenario}`: {_cell(describe(scenario))}. The car is the `{config.vehicle}` "
             f"preset (kinematic setup `{config.setup}`) at {config.speed_kmh:g} km/h on the `{config.fidelity}` "
             "fidelity unless the arguments below say otherwise; every option of the table can be given to "
             "`gymnasium.make`.", "",
             "## Action space", "",
             "`Box(-1, 1, (1,), float32)`: the combined bar torque T_arb as a fraction of `max_roll_torque` "
             f"(default the vehicle's actuator limit, {base.design_spec.max_torque_nm:g} N m for this car). Values "
             "outside [-1, 1] are clipped; NaN or inf raise ValueError. Positive T_arb leans the body into a left "
             "turn; with kinematic setup 1 it yaws the car to the left.", "",
             "## Observation space", "",
             "Each entry is a signal divided by its nominal scale (multiply by the scale to read the SI value; "
             f"clipped to +-{config_module.OBSERVATION_BOUND:g} scales). The default observation:", "",
             "| index | signal | scale | unit |", "|---|---|---|---|"]
    for i, signal in enumerate(DEFAULT_OBSERVATION):
        lines.append(f"| {i} | `{signal}` | {OBSERVATION_SCALES[signal]:.6g} | {_unit(signal)} |")
    lines += ["", "`observation=[...]` picks other signals (any of: "
              + ", ".join(f"`{s}`" for s in sorted(OBSERVATION_SCALES)) + "); `preview_s` > 0 appends "
              f"{PREVIEW_POINTS} road heights per side ahead of the front axle (scale {PREVIEW_SCALE_M:g} m); "
              "`sensors=\"production\"` observes a production car's sensors instead, with their errors.", "",
              "## Rewards", "",
              "The reward is minus the step's cost, c_k = dt * sum_i w_i (s_i / n_i)^2 (`aarb_env.episode.rewards`), "
              "the thesis's quadratic cost (ch. 3) over the terms below; the env's reward is the classical "
              f"controllers' design cost. The default weights are the preset of the driver mode (`{config.driver}` "
              "here; `reward=` takes a preset or a mapping of weights):", "",
              "| term | signal s_i | scale n_i | unit | weight w_i, in_loop | weight w_i, hands_off |",
              "|---|---|---|---|---|---|"]
    for term, spec in TERMS.items():
        weights = [PRESETS[p].get(term, 0.0) for p in ("in_loop", "hands_off")]
        lines.append(f"| `{term}` | `{spec.signal}` | {spec.scale:.6g} | {spec.unit} | {weights[0]:g} | "
                     f"{weights[1]:g} |")
    lines += ["", f"An episode that ends early (below) is priced r_min / (1 - gamma) = {cost.termination_penalty:.4g} "
              f"on its last step (r_min = {cost.r_min:.4g}: every term at its bound "
              + ", ".join(f"{k} {v:.4g}" for k, v in TERM_BOUNDS.items())
              + f"; gamma = {config.gamma:g}), so that ending early never pays. "
              + ("This ID divides each reward by the passive car's cost of the same episode (plus "
                 "`normalize_floor` per second): rewards are relative to doing nothing; `info[\"cost\"]` is never "
                 "normalised." if config.normalized else
                 "Rewards are not normalised here (`normalize=True` divides them by the passive car's cost of the "
                 "same episode)."),
              "", "## Starting state", "",
              "Every car starts in its static equilibrium on the lane centre at the configured speed: every state "
              "of the plant, the steering system and the actuator at zero, so the first observation is all zeros; "
              "the scenario's road, wind and hand torque begin later in the episode (its description above). "
              "`reset(seed=...)` seeds what the episode draws (a `mixed` scenario, randomised vehicles, sensor "
              "noise); `reset(options={\"scenario\": ...})` drives another scenario in this episode.",
              "", "## Episode end", "",
              f"- **terminated**: |roll| > {ROLL_LIMIT_RAD * 180 / 3.141592653589793:g} deg (rollover risk), "
              f"|lateral_deviation| > {LANE_LIMIT_M:g} m (lane departure), or a non-finite (diverged) state.",
              f"- **truncated**: the scenario's time is up ({scenario.duration_s:g} s).",
              "", "## Arguments", "",
              "Every option of `gymnasium.make(\"" + env_id + "\", ...)` (`aarb_env.episode.config.EnvConfig`; an "
              "unknown one is refused, naming the allowed ones). Defaults are this ID's:", "",
              "| argument | default | meaning |", "|---|---|---|"]
    docs = attribute_docs(EnvConfig)
    for f in dataclasses.fields(EnvConfig):
        lines.append(f"| `{f.name}` | `{_default(f, kwargs)!r}` | {_cell(docs.get(f.name, ''))} |")
    lines += ["", "## Version history", "", "| version | what it is |", "|---|---|"]
    for version, what in sorted(VERSION_HISTORY.items(), reverse=True):
        lines.append(f"| v{version} | {_cell(what)} |")
    env.close()
    return "\n".join(lines) + "\n"


def envs_index() -> str:
    lines = ["# Environments", "", "Every registered ID (`aarb_env.registration.ENV_IDS`), registered on `import "
             "aarb_env`. They share one env class (`aarb_env.envs.env.AARBEnv`) and a native batched vector env "
             "(`AARBVectorEnv`); an ID fixes the scenario and the default driver mode, every other option is an "
             "argument. A number quoted with an ID means one thing: a change that moves any score is a new version.",
             "", "| ID | scenario | default driver | thesis |", "|---|---|---|---|"]
    for env_id, kwargs in ENV_IDS.items():
        name = page_name(env_id)
        text, section = DESCRIPTIONS[name.rsplit("-v", 1)[0]]
        lines.append(f"| [{env_id}]({name}.md) | {_cell(text)} | `{kwargs['driver']}` | {section or '-'} |")
    return "\n".join(lines) + "\n"


def vehicles_page() -> str:
    """Every preset's parameter table (value, unit, source) and derived figures."""
    from aarb_env.analysis.vehicle_figures import figures_for, format_figures, parameter_table
    from aarb_env.physics.vehicle import PRESETS

    lines = ["# Vehicles", "", "The presets (`aarb_env.physics.vehicle.PRESETS`) with every parameter's value, unit "
             "and source, and the figures a vehicle engineer checks first (`aarb vehicle show NAME`). A vehicle of "
             "one's own: a file or mapping over a preset ([Bring your own](../controllers/your-own.md)). Setup 1 is "
             "each car's own K&C, setup 2 the same with the roll steer reversed (thesis 4.3).", ""]
    for name, preset in PRESETS.items():
        lines += [f"## {name}", "", preset.summary + ".", "", "```", format_figures(figures_for(name)), "```", "",
                  "| parameter | value | unit | source |", "|---|---|---|---|"]
        for row in parameter_table(name):
            lines.append(f"| `{row.key}` | {_cell(row.value)} | {row.unit} | {_cell(row.source)} |")
        lines.append("")
    return "\n".join(lines)


def cli_page() -> str:
    """Every ``aarb`` command's help, from the parser."""
    from agents.cli import build_parser

    parser = build_parser()
    lines = ["# Command line", "", f"`aarb` (aarb-gym {aarb_env.__version__}): every command with its options, as "
             "`aarb COMMAND --help` prints them.", "", "```", parser.format_help().rstrip(), "```", ""]
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))  # noqa: SLF001
    for name, sub in commands.choices.items():
        lines += [f"## aarb {name}", "", "```", sub.format_help().rstrip(), "```", ""]
        nested = [a for a in sub._actions if isinstance(a, argparse._SubParsersAction)]  # noqa: SLF001
        for action in nested:
            for child, parser_of in action.choices.items():
                lines += [f"### aarb {name} {child}", "", "```", parser_of.format_help().rstrip(), "```", ""]
    return "\n".join(lines)


def pages() -> dict[str, str]:
    """{path under docs/: Markdown} of every generated page."""
    out = {"envs/index.md": envs_index(), "physics/vehicles.md": vehicles_page(), "reference/cli.md": cli_page()}
    out.update({f"envs/{page_name(env_id)}.md": env_page(env_id) for env_id in ENV_IDS})
    return out


if __name__ == "__main__" or __name__ == "<run_path>":
    import os

    import mkdocs_gen_files

    os.environ.setdefault("COLUMNS", "100")  # argparse's help width: the same on every machine
    for path, text in pages().items():
        with mkdocs_gen_files.open(path, "w") as handle:
            handle.write(text)
