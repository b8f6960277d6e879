"""The ``aarb`` command line: the commands' parsers and handlers; the larger commands keep theirs in a module of
their own here (``leaderboard``, ``vehicle``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import aarb_env
from aarb_env.physics.vehicle import KINEMATIC_SETUPS, KMH, VEHICLES
from agents.cli.arguments import count, output_dir, output_file, run_dir, storage_url
from agents.cli.errors import fail

VEHICLE_HELP = (f"a preset ({', '.join(VEHICLES)}; aarb vehicle list), a vehicle file (YAML or TOML) or its path "
                "(default large_suv)")


def _configs(args: argparse.Namespace) -> int:
    from agents.config.shipped import description, shipped_dir, shipped_names

    print(f"shipped configs ({shipped_dir()}); use a name where a file is asked, e.g. aarb train ppo_bump")
    width = max(len(name) for name in shipped_names())
    for name in shipped_names():
        print(f"  {name:<{width}}  {description(shipped_dir() / (name + '.yaml'))}")
    return 0


def _scenarios(args: argparse.Namespace) -> int:
    from aarb_env.physics.scenarios import SCENARIOS, describe, make_scenario, mixed_table

    width = max(len(name) for name in SCENARIOS)
    for name in SCENARIOS:
        if name != "mixed":
            print(f"{name:<{width}}  {describe(make_scenario(name))}")
    print(f"\n{'mixed':<{width}}  one kind with equal chances, then its parameters (the training distribution):")
    print(mixed_table())
    return 0


def _policies(args: argparse.Namespace) -> int:
    from agents.evaluation.plugins import CONTRACT_VERSION, ENTRY_POINT_GROUP, registered

    names = registered()
    width = max(len(name) for name in names)
    print(f"policies (contract v{CONTRACT_VERSION}: agents.evaluation.plugins); give a name to --policies, or an "
          f"import path package.module:Factory; packages register names in the entry-point group {ENTRY_POINT_GROUP}")
    for entry in names.values():
        origin = entry.distribution + (f" {entry.version}" if entry.version else "")
        print(f"  {entry.name:<{width}}  {entry.target}  ({origin})")
    return 0


def _plant(args: argparse.Namespace) -> int:
    from aarb_env.physics.plant import full_model, reduced_model, thesis_reference_model
    from aarb_env.physics.vehicle_spec import resolve_vehicle

    params = resolve_vehicle(args.vehicle, args.setup)
    if args.model == "thesis":
        model = thesis_reference_model()
    else:
        build = reduced_model if args.model == "reduced" else full_model
        model = build(params, args.speed_kmh * KMH)
    if not args.compare_thesis:
        np.set_printoptions(linewidth=160, precision=5)
        print(model)
        return 0
    ours, published = reduced_model(params, args.speed_kmh * KMH).A, thesis_reference_model().A
    print(f"A.1 published vs ours ({args.vehicle}/{args.setup}, {args.speed_kmh:g} km/h)")
    print(f"{'entry':>8} {'published':>11} {'ours':>11} {'rel. error':>11}")
    for (i, j), value in np.ndenumerate(published):
        if value != 0.0 or ours[i, j] != 0.0:
            rel = (ours[i, j] - value) / value if value else float("inf")
            print(f"A({i + 1},{j + 1}) {value:11.5g} {ours[i, j]:11.5g} {rel:+11.2%}")
    return 0


def _train(args: argparse.Namespace) -> int:
    from agents.config.experiment import ConfigError
    from agents.training.train import resume, train_file

    try:
        if args.resume:
            resume(args.resume, progress_bar=None)
        else:
            if args.config is None:
                raise ConfigError("give a CONFIG file (or --resume RUN_DIR)")
            from agents.config.shipped import resolve
            train_file(resolve(args.config), args.set, progress_bar=None)
    except (ConfigError, FileNotFoundError) as error:
        return fail("train", error)
    except KeyboardInterrupt:
        return 130
    return 0


def _eval(args: argparse.Namespace) -> int:
    from agents.config.experiment import ConfigError
    from agents.config.shipped import default_benchmark
    from agents.evaluation.evaluate import default_workers
    from agents.evaluation.policy_specs import parse_policies, with_references
    from agents.evaluation.run import run_eval
    from agents.evaluation.suite import load_suite, parse_suite
    from agents.io import new_run_dir
    from agents.protocol.report import discrimination_line, protocol_text, summarize

    if args.quick and not args.stress:
        return fail("eval", "--quick goes with --stress")
    try:
        from agents.config.shipped import resolve
        if args.stress:
            from agents.evaluation.stress import STRESS_SUITE
            suite = load_suite(resolve(args.suite, "suite")) if args.suite else STRESS_SUITE
        else:
            suite = load_suite(resolve(args.suite, "suite") if args.suite else default_benchmark())
        flags = {key: getattr(args, key) for key in ("vehicles", "scenarios", "setups", "drivers", "fidelities",
                                                     "policies") if getattr(args, key)}
        if args.seeds is not None:
            flags["seeds"] = args.seeds
        if args.heldout is not None:
            flags["heldout"] = args.heldout
        if flags:
            suite = parse_suite({**suite.to_dict(), **flags}, "command line")
        specs = parse_policies(suite.policies)
        if args.stress:
            from agents.evaluation.stress import check_references
            check_references(suite)
        else:
            complete = with_references(specs)
            if len(complete) > len(specs):
                added = [s.label for s in complete[:len(complete) - len(specs)]]
                print(f"aarb eval: adding the references {added}: every score is measured against them",
                      file=sys.stderr)
            specs = complete
    except (ConfigError, ValueError) as error:
        return fail("eval", error)
    out_dir = Path(args.out_dir) if args.out_dir else new_run_dir("runs", "stress" if args.stress else "eval")
    if args.stress:
        from agents.evaluation.stress import run, write
        try:
            result = run(suite, specs, quick=args.quick, workers=args.workers or default_workers())
        except KeyboardInterrupt:
            return 130
        print(f"stress report: {write(out_dir, result)} ({result['seconds']:.0f} s)")
        return 0
    try:
        report, rows = run_eval(suite, specs, out_dir, workers=args.workers or default_workers())
    except KeyboardInterrupt:
        print(f"aarb eval: interrupted; the finished cells are kept in {out_dir / 'cells'}: run the same command "
              f"with --out-dir {out_dir} to continue", file=sys.stderr)
        return 130
    print(protocol_text(rows))
    print(discrimination_line(summarize(rows)))
    print(f"report: {report}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from agents.bench.benchmark import main_args
    from agents.errors import ConfigError

    if args.status:
        from agents.bench.status import bench_status

        try:
            print(bench_status(args.status))
        except ConfigError as error:
            return fail("bench", str(error))
        return 0
    if args.ray is None:
        return main_args(args)
    from agents.scale_out.ray_cluster import RayCluster

    try:  # connected before the benchmark's directory is made: an unreachable cluster leaves nothing behind
        cluster = RayCluster(args.ray)
    except ConfigError as error:
        return fail("bench", str(error))
    try:
        return main_args(args, cluster)
    finally:
        cluster.close()


def _sweep(args: argparse.Namespace) -> int:
    from agents.scale_out.sweep import main_args

    return main_args(args)


def _analyze(args: argparse.Namespace) -> int:
    from aarb_env.analysis import analyze, format_report

    report = analyze(args.vehicle, args.setup, args.speed_kmh, out_dir=args.out_dir)
    print(format_report(report))
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from agents.reproduce import main_args

    return main_args(args)


def os_error(error: OSError) -> str:
    """A failed file operation, naming the file: 'runs/x/results.csv: No space left on device'."""
    if error.filename is None:
        return str(error.strerror or error)
    other = f" -> {error.filename2}" if error.filename2 else ""
    return f"{error.filename}{other}: {error.strerror or error}"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="aarb",
        description="aarb-gym: reinforcement-learning agents and classical controllers steer a car "
                    "with its active anti-roll bars.",
        epilog="Run 'aarb COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"aarb-gym {aarb_env.__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    plant = commands.add_parser("plant",
                                help="print the roll-yaw plant (state-space model) or compare it to the thesis",
                                description="Print a roll-yaw state-space model built from vehicle parameters.")
    plant.add_argument("--vehicle", default="large_suv", help=VEHICLE_HELP)
    plant.add_argument("--setup", default="setup1", choices=sorted(KINEMATIC_SETUPS))
    plant.add_argument("--model", default="reduced", choices=("reduced", "full", "thesis"),
                       help="reduced: 8 states (eq. 2.44); full: 16 states (eq. 2.41); thesis: appendix A.1/A.2/A.5")
    plant.add_argument("--speed-kmh", type=float, default=100.0, help="forward speed [km/h] (default 100)")
    plant.add_argument("--compare-thesis", action="store_true",
                       help="print the published A.1 next to ours with the relative error")
    plant.set_defaults(handler=_plant)

    analyze = commands.add_parser("analyze", help="poles, controllability, H-infinity norms, DC gains, Bode plots "
                                                  "and the K&C sensitivity table (thesis 2.9, 2.11, 3.2, 4.4)")
    analyze.add_argument("--vehicle", default="large_suv", help=VEHICLE_HELP)
    analyze.add_argument("--setup", default="setup1", choices=sorted(KINEMATIC_SETUPS))
    analyze.add_argument("--speed-kmh", type=float, default=100.0, help="forward speed [km/h] (default 100)")
    analyze.add_argument("--out-dir", default=None, type=output_dir, help="write the Bode and pole plots (PNG) here")
    analyze.set_defaults(handler=_analyze)

    reproduce = commands.add_parser(
        "reproduce", help="recompute every quantitative claim of the thesis (ch. 2, 4, 5) and write reproduction.md",
        description="Recompute every quantitative claim of the thesis's chapters 2, 4 and 5 on our model: the "
                    "plant (A.1, poles, PBH, H-infinity norms, DC gains), the K&C tables 4.1/4.2, fig. 4.4 and "
                    "the chapter-5 scenarios (passive vs LQR/LQI/H-infinity with the thesis's tunings, setups 1 "
                    "and 2, in the loop and hands off). Writes reproduction.md (one row per claim: thesis value, "
                    "ours, verdict and reason), reproduction.json and the PNG figures (about 30 s on 2 cores).",
        epilog="example: aarb reproduce --out-dir runs/reproduce")
    reproduce.add_argument("--out-dir", type=output_dir, help="output directory (default runs/reproduce-<timestamp>)")
    reproduce.add_argument("--cases", nargs="+", metavar="SECTION",
                           help="chapter-5 cases to run, by thesis section (default all: 5.1.1 5.1.2 5.2.1 5.2.2 "
                                "5.3.1 5.3.2); the plant, K&C and fig. 4.4 rows always run")
    reproduce.add_argument("--fidelity", default="full",
                           help="model of the simulations: full (default; 16 states with unsprung masses), design "
                                "(the reduced 8-state model) or nonlinear (about 2 minutes)")
    reproduce.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    reproduce.add_argument("--compare", metavar="JSON",
                           help="an earlier run's reproduction.json: its verdicts in a column beside ours")
    reproduce.set_defaults(handler=_reproduce)

    shipped = commands.add_parser("configs", help="list the shipped configs and benchmark files by name",
                                  description="The configs shipped with aarb-gym: give a name where a file is asked.")
    shipped.set_defaults(handler=_configs)

    scenarios = commands.add_parser("scenarios", help="list the named scenarios and the mixed distribution's ranges",
                                    description="The thesis's scenarios (their default episode) and the table of "
                                                "kinds and parameter ranges the `mixed` training distribution draws.")
    scenarios.set_defaults(handler=_scenarios)

    policies = commands.add_parser("policies", help="list every policy name: the baselines and those installed "
                                                    "packages register (entry points aarb_gym.policies)",
                                   description="The policy names --policies takes, each with its factory and the "
                                               "package it comes from.")
    policies.set_defaults(handler=_policies)

    train = commands.add_parser("train", help="train PPO or SAC from a YAML config (a file or a shipped name)",
                                description="Train an agent; Ctrl-C saves a checkpoint, --resume continues it.")
    train.add_argument("config", nargs="?", help="the experiment's YAML file or a shipped config's name "
                                                 "(aarb configs), e.g. ppo_mixed_hands_off")
    train.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                       help="override a config value (parsed as YAML), e.g. --set algo.learning_rate=1e-4")
    train.add_argument("--resume", metavar="RUN_DIR", type=run_dir,
                       help="continue the run in RUN_DIR from its newest checkpoint")
    train.set_defaults(handler=_train)
    evaluation = commands.add_parser(
        "eval", help="evaluate baselines and trained agents on a suite; writes results.csv/json and report.md",
        description="Every policy on every cell (scenario x setup x driver x fidelity) on the same seeds. "
                    "Policies: baseline names, run directories or model files (LABEL=PATH[,PATH...] groups runs "
                    "trained for different setups / driver modes under one label).")
    evaluation.add_argument("--suite", help="a suite YAML file or shipped name (or a benchmark file: its 'suite' "
                                            "section); default: the shipped benchmark's suite")
    evaluation.add_argument("--policies", nargs="+", metavar="POLICY", help="overrides the suite's policies")
    evaluation.add_argument("--vehicles", nargs="+", metavar="VEHICLE",
                            help="presets or vehicle files (aarb vehicle list); each gets every cell")
    evaluation.add_argument("--scenarios", nargs="+", metavar="SCENARIO")
    evaluation.add_argument("--setups", nargs="+", metavar="SETUP")
    evaluation.add_argument("--drivers", nargs="+", metavar="DRIVER")
    evaluation.add_argument("--fidelities", nargs="+", metavar="FIDELITY")
    evaluation.add_argument("--seeds", type=count(1), help="number of seeds (0 .. N-1)")
    evaluation.add_argument("--heldout", type=count(0), metavar="K",
                            help="held-out mixed episodes of the test split per "
                                 "setup x driver x fidelity (0: none)")
    evaluation.add_argument("--stress", action="store_true",
                            help="the stress protocol: every policy on perturbed cars (mass, speed, K&C, tyres, "
                                 "friction, driver delay, sensor noise, actuator; a joint draw); writes stress.md")
    evaluation.add_argument("--quick", action="store_true", help="with --stress: each property's extreme values only")
    evaluation.add_argument("--workers", type=count(1), default=None, help="worker processes (default: up to 2)")
    evaluation.add_argument("--out-dir", type=output_dir, help="output directory (default runs/eval-<timestamp>)")
    evaluation.set_defaults(handler=_eval)

    bench = commands.add_parser(
        "bench", help="the benchmark: train PPO/SAC, evaluate them against every baseline, write the report",
        description="Train the benchmark's agents, evaluate them and the classical baselines on the thesis's "
                    "scenarios, and write runs/bench-<timestamp>/report.md (up to 30 minutes on 2 cores: the "
                    "published runs took 1029 s and 1732 s).")
    bench.add_argument("benchmark", nargs="?", help="a benchmark YAML file or shipped name (default: benchmark)")
    bench.add_argument("--quick", action="store_true",
                       help="tiny budgets and fewer cells: a smoke test of about 1.5 minutes")
    bench.add_argument("--output-dir", type=output_dir,
                       help="where the bench-<timestamp> directory goes (default: runs)")
    bench.add_argument("--resume", metavar="BENCH_DIR", type=run_dir, help="finish an interrupted benchmark")
    bench.add_argument("--seeds", type=count(1), metavar="N", help="training seeds per agent (0 .. N-1; default: the "
                                                              "benchmark file's, 3)")
    bench.add_argument("--ray", nargs="?", const="auto", metavar="ADDRESS",
                       help="run every training, the tuning and every cell as tasks on a running Ray cluster: "
                            "auto (the cluster this machine is a node of) or the head's HOST:PORT; the "
                            "benchmark's directory must be on a file system every node shares")
    bench.add_argument("--status", metavar="BENCH_DIR", type=run_dir,
                       help="a benchmark's progress (trainings, tuning, cells, report), read from its directory")
    bench.set_defaults(handler=_bench)

    from agents.cli import leaderboard, vehicle

    leaderboard.add_parser(commands)
    vehicle.add_parser(commands)

    sweep = commands.add_parser(
        "sweep", help="a hyperparameter search on Optuna: workers on one machine or many pull trials from one study",
        description="One sweep worker: create the study (with --trials N) or join it, and train trials until none "
                    "is left. Objective: the validation IQM over the space's training seeds (never the test split); "
                    "a median or Hyperband pruner stops bad trials. Start the same command in several terminals "
                    "or machines to run workers in parallel.",
        epilog="examples: aarb sweep ppo_mixed_in_loop --space ppo_in_loop --trials 12; "
               "aarb sweep --status --study ppo_mixed_in_loop--ppo_in_loop; "
               "aarb sweep --export ppo_mixed_in_loop--ppo_in_loop")
    sweep.add_argument("config", nargs="?", help="the experiment config swept (a file or a shipped name)")
    sweep.add_argument("--space", help="the search-space YAML (a file or a shipped name: configs/sweeps/)")
    sweep.add_argument("--trials", type=count(1), help="the study's budget of trials (when it is created)")
    sweep.add_argument("--storage", type=storage_url,
                       help="postgresql://USER:PASSWORD@HOST:PORT/DB for workers on many machines "
                            "(default: the embedded journal runs/optuna.journal)")
    sweep.add_argument("--study", help="the study's name (default: <config>--<space>)")
    sweep.add_argument("--seeds", type=count(1), help="training seeds per trial (default: the space's)")
    sweep.add_argument("--heartbeat", type=count(1), default=60, metavar="SECONDS",
                       help="PostgreSQL: a trial silent for 3 heartbeats is failed and queued again (default 60)")
    sweep.add_argument("--output-dir", type=output_dir,
                       help="where sweep-<study>/ goes (default: the config's output_dir)")
    sweep.add_argument("--status", action="store_true", help="print the study's progress table")
    sweep.add_argument("--export", metavar="STUDY", help="write the study's best trial as a config file")
    sweep.add_argument("--output", "-o", type=output_file,
                       help="with --export: the file to write (default <study>-best.yaml)")
    sweep.set_defaults(handler=_sweep)
    return parser


def main(argv: list[str] | None = None) -> int:
    from agents import check_baselines_package

    try:
        check_baselines_package()
    except ImportError as error:
        print(f"aarb: error: {error}", file=sys.stderr)
        return 2
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.handler(args)
    except ValueError as error:
        return fail(args.command, error)
    except OSError as error:  # a file that cannot be written: a full disk, a folder that is a file, no permission
        return fail(args.command, os_error(error))


__all__ = ["build_parser", "main"]
