"""``gaitopt params``: the gait parameters of Table I, as a table or JSON."""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence

from gaitopt.cli import options


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``params`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser("params", help="list the gait parameters of Table I")
    options.add_json(p, "the parameters (a list)")
    options.add_robot(p)
    p.set_defaults(func=params_command)


def params_command(args: argparse.Namespace) -> int:
    """Every parameter: name, symbol, unit, range, default, sets, description."""
    from gaitopt.cli.own_robot import parameters_of
    from gaitopt.params import PARAMETER_SETS

    parameters, scaled = parameters_of(args)  # Table I's, or scaled to --robot's robot
    rows = []
    for p in parameters:
        sets = [s.name for s in PARAMETER_SETS.values() if p.name in s.names]
        rows.append(
            {
                "name": p.name,
                "symbol": p.symbol,
                "unit": p.unit,
                "low": p.low,
                "high": p.high,
                "default": p.default,
                "sets": sets,
                "table_i": not p.extension,
                "description": p.description,
            }
        )
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(params_text(rows) + (f"\n{scaled}" if scaled else ""))
    return 0


def params_text(rows: Sequence[dict]) -> str:
    """``gaitopt params``'s table: name, the paper's symbol, unit, range, default, sets
    and what the parameter does."""
    sets_width = max(len(",".join(r["sets"])) for r in rows)
    symbol_width = max(len(r["symbol"]) for r in rows)
    lines = [
        f"{'name':17s} {'symbol':{symbol_width}s} {'unit':4s} {'range':>13s} {'default':>7s}  "
        f"{'sets':{sets_width}s}  description"
    ]
    for r in rows:
        rng = f"[{r['low']:.3g}, {r['high']:.3g}]"
        sets = ",".join(r["sets"])
        lines.append(
            f"{r['name']:17s} {r['symbol']:{symbol_width}s} {r['unit']:4s} {rng:>13s} "
            f"{r['default']:>7.3g}  {sets:{sets_width}s}  {r['description']}"
        )
    return "\n".join(lines)
