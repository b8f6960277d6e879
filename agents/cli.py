"""The ``aarb`` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np

import aarb_env
from aarb_env.vehicle import KINEMATIC_SETUPS, KMH, VEHICLES


def _plant(args: argparse.Namespace) -> int:
    from aarb_env.plant import full_model, reduced_model, thesis_reference_model
    from aarb_env.vehicle import preset

    params = preset(args.vehicle, args.setup)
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
    from agents.config import ConfigError
    from agents.train import resume, train_file

    try:
        if args.resume:
            resume(args.resume, progress_bar=None)
        else:
            if args.config is None:
                raise ConfigError("give a CONFIG file (or --resume RUN_DIR)")
            train_file(args.config, args.set, progress_bar=None)
    except (ConfigError, FileNotFoundError) as error:
        print(f"aarb train: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    return 0


def _analyze(args: argparse.Namespace) -> int:
    from aarb_env.analysis import analyze, format_report

    report = analyze(args.vehicle, args.setup, args.speed_kmh, out_dir=args.out_dir)
    print(format_report(report))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="aarb",
        description="aarb-gym: reinforcement-learning agents and classical controllers steer a car "
                    "with its active anti-roll bars.",
        epilog="Run 'aarb COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"aarb-gym {aarb_env.__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    plant = commands.add_parser("plant", help="print the roll-yaw plant (state-space model) or compare it to the thesis",
                                description="Print a roll-yaw state-space model built from vehicle parameters.")
    plant.add_argument("--vehicle", default="sedan", choices=VEHICLES)
    plant.add_argument("--setup", default="setup1", choices=sorted(KINEMATIC_SETUPS))
    plant.add_argument("--model", default="reduced", choices=("reduced", "full", "thesis"),
                       help="reduced: 8 states (eq. 2.44); full: 16 states (eq. 2.41); thesis: appendix A.1/A.2/A.5")
    plant.add_argument("--speed-kmh", type=float, default=100.0, help="forward speed [km/h] (default 100)")
    plant.add_argument("--compare-thesis", action="store_true",
                       help="print the published A.1 next to ours with the relative error")
    plant.set_defaults(handler=_plant)

    analyze = commands.add_parser("analyze", help="poles, controllability, H-infinity norms, DC gains, Bode plots "
                                                  "and the K&C sensitivity table (thesis 2.9, 2.11, 3.2, 4.4)")
    analyze.add_argument("--vehicle", default="sedan", choices=VEHICLES)
    analyze.add_argument("--setup", default="setup1", choices=sorted(KINEMATIC_SETUPS))
    analyze.add_argument("--speed-kmh", type=float, default=100.0, help="forward speed [km/h] (default 100)")
    analyze.add_argument("--out-dir", default=None, help="write the Bode and pole plots (PNG) here")
    analyze.set_defaults(handler=_analyze)

    train = commands.add_parser("train", help="train PPO or SAC from a YAML config (see configs/)",
                                description="Train an agent; Ctrl-C saves a checkpoint, --resume continues it.")
    train.add_argument("config", nargs="?", help="the experiment's YAML file, e.g. configs/ppo_mixed_hands_off.yaml")
    train.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                       help="override a config value (parsed as YAML), e.g. --set algo.learning_rate=1e-4")
    train.add_argument("--resume", metavar="RUN_DIR", help="continue the run in RUN_DIR from its newest checkpoint")
    train.set_defaults(handler=_train)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.handler(args)
    except ValueError as error:
        print(f"aarb {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
