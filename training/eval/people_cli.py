"""``synthgen evaluate --data PEOPLE.json``: the people-v1 branch of ``evaluate`` (arguments and run).

``--data`` that is a people-v1 file (or a folder with a people-v1 ``people.json``) selects this
evaluation; see :mod:`training.eval.people_eval`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from synthgen.errors import UsageError

PREDICTIONS = ("model", "oracle", "constant")


def add_people_args(parser: argparse.ArgumentParser) -> None:
    """The people-v1 options of ``evaluate`` (a group of their own)."""
    g = parser.add_argument_group("people-v1 data (--data PEOPLE.json: person boxes with metric centres)")
    g.add_argument("--prediction", choices=PREDICTIONS, default="model",
                   help="what fills the model row: the --checkpoint's depth (default), or the oracle's or the "
                        "constant baseline's depth (checks of the evaluator; no checkpoint needed)")
    g.add_argument("--compare", default=None, metavar="CKPT",
                   help="a second checkpoint: its rows, and a paired comparison with --checkpoint on the same people")
    g.add_argument("--person-depth", choices=("band-median", "box-median", "band-p25"), default="band-median",
                   help="person depth from the depth map in the box: median of the central band (default), "
                        "median of the whole box, or 25th percentile of the band")
    g.add_argument("--band", type=float, default=1.0 / 3.0,
                   help="central band width and height as a fraction of the box (default 1/3)")
    g.add_argument("--surface-offset", type=float, default=0.1, metavar="M",
                   help="metres from the visible surface to the body centre, added to the person depth "
                        "(default 0.1)")
    g.add_argument("--person-height", type=float, default=1.70, metavar="M",
                   help="standing height for the people-height baseline and the heights alignment "
                        "(default 1.70 m)")
    g.add_argument("--bootstrap", type=int, default=1000,
                   help="bootstrap resamples of frames for the 95%% CIs (default 1000; 0: none)")


def wants_people(args: argparse.Namespace) -> bool:
    """True when ``--data`` is people-v1 data."""
    from synthgen.dataset.people_v1 import is_people_file

    return is_people_file(args.data)


def _check(args: argparse.Namespace) -> None:
    for flag, bad in (("--align", args.align is not None), ("--median-scaling", args.median_scaling),
                      ("--eigen-crop", args.eigen_crop)):
        if bad:
            raise UsageError(f"{flag}: not for people-v1 data (it always reports the metric, heights, camera "
                             f"and frame alignments)")
    if args.data_kind != "auto":
        raise UsageError(f"--data-kind {args.data_kind}: people-v1 data is detected from the file")
    if args.prediction == "model" and args.checkpoint is None:
        raise UsageError("--checkpoint is needed for --prediction model (or give --prediction oracle|constant)")
    for flag, path in (("--checkpoint", args.checkpoint), ("--compare", args.compare)):
        if path is not None and not Path(path).is_file():
            raise UsageError(f"{flag} {path}: no such file")
    if not 0.0 < args.band <= 1.0:
        raise UsageError(f"--band {args.band}: must be in (0, 1]")
    if not abs(args.surface_offset) < 2.0:
        raise UsageError(f"--surface-offset {args.surface_offset}: must be a number of metres, |offset| < 2")
    if not 1.0 <= args.person_height <= 2.3:
        raise UsageError(f"--person-height {args.person_height}: must be 1.0-2.3 metres")
    if args.bootstrap < 0:
        raise UsageError(f"--bootstrap {args.bootstrap}: must be >= 0")
    if args.limit is not None and args.limit < 1:
        raise UsageError(f"--limit {args.limit}: must be >= 1")
    if args.out is not None and Path(args.out).is_dir():
        raise UsageError(f"--out {args.out}: is a directory (expected a .json file name)")


def _models(args: argparse.Namespace, people: Any, estimator: Any) -> list[Any]:
    from .people_eval import constant_depth, constant_method, model_method, oracle_method

    if args.prediction == "oracle":
        models = [oracle_method("prediction=oracle")]
    elif args.prediction == "constant":
        models = [constant_method(constant_depth(people, estimator, args.limit) - estimator.offset_m,
                                  "prediction=constant")]
    else:
        models = []
    if args.prediction == "model" or args.compare is not None:
        from .inference import Predictor

        for path in ([args.checkpoint] if args.prediction == "model" else []) + \
                    ([args.compare] if args.compare else []):
            name = Path(path).stem if Path(path).stem not in ("latest", "best") else \
                f"{Path(path).parent.parent.name}/{Path(path).stem}"
            while name in [m.name for m in models]:
                name += "'"
            models.append(model_method(name, Predictor(path, device=args.device)))
    return models


def run_people_evaluation(args: argparse.Namespace) -> int:
    """Evaluate on people-v1 data: print the report, optionally save JSON; returns 0."""
    _check(args)
    from synthgen.dataset.people_v1 import load_people

    from .people_boxes import Estimator
    from .people_eval import evaluate_people
    from .people_report import report

    people = load_people(args.data)  # refuses a truncated or malformed file before any model is loaded
    estimator = Estimator(args.person_depth, args.band, args.surface_offset, args.person_height)
    result = evaluate_people(people, _models(args, people, estimator), estimator=estimator, n_boot=args.bootstrap,
                             limit=args.limit, progress=not args.no_progress)
    result["data"], result["checkpoint"], result["compare"] = str(people.path), args.checkpoint, args.compare
    print(report(result))
    if args.out is not None:
        from synthgen.dataset.format import write_json

        from .metrics import json_safe

        write_json(args.out, json_safe(result))
        print(f"saved {args.out}")
    return 0
