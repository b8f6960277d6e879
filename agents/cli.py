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
