#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plane extraction (and classification) of every PCD under a folder, one Dask task per file.

    batch_dask.py IN_DIR --out OUT_DIR [--scheduler tcp://host:8786] [--workers N]

Each IN_DIR/**/<stem>.pcd gives OUT_DIR/<stem>.json, the document `roomscan extract IN --classify --planes OUT.json`
writes for it (with --no-classify: that of `roomscan extract IN --planes OUT.json`), the same planes and numbers.
Without --scheduler the tasks run on a distributed.LocalCluster of --workers workers on this machine; with it, on
that Dask cluster, whose workers need the roomscan module (PYTHONPATH or cmake --install) and the files at the same
paths. Progress goes to stderr, one line per file; a file that fails is reported with its error while the others
finish, and the exit status is then 1.
"""

import argparse
import logging
import os
import pathlib
import sys
import time


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="Extraction parameters: python3 -c 'import roomscan; help(roomscan.extract_planes)'")
    p.add_argument("in_dir", type=pathlib.Path, help="folder searched for *.pcd (recursively)")
    p.add_argument("--out", required=True, type=pathlib.Path, help="folder of the <stem>.json documents")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    p.add_argument("--processes", action="store_true",
                   help="LocalCluster workers as processes (default: threads of this process; the extraction "
                        "releases the GIL, so threads run in parallel and start in a fraction of the time)")
    p.add_argument("--no-classify", dest="classify", action="store_false", help="planes without classes")
    p.add_argument("--up", default="auto",
                   help="up for the classes: auto (as `roomscan extract`: from the planes, else the VIEWPOINT "
                        "orientation) or x,y,z")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="an extraction parameter (e.g. cell_size=0.1); repeatable")
    args = p.parse_args(argv)
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    if not args.in_dir.is_dir():
        p.error(f"IN_DIR '{args.in_dir}' is no folder")
    return args


def parse_up(text):
    if text == "auto":
        return "auto"
    try:
        up = tuple(float(v) for v in text.split(","))
    except ValueError:
        up = ()
    if len(up) != 3:
        raise ValueError(f"--up must be auto or x,y,z, got '{text}'")
    return up


def parse_params(pairs):
    """NAME=VALUE pairs as extract_planes keywords: numbers, true/false, or names (for the enum parameters)."""
    import json
    params = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ValueError(f"--param must be NAME=VALUE, got '{pair}'")
        try:
            params[name] = json.loads(value)
        except ValueError:
            params[name] = value  # a name such as msac or hull
    return params


def output_paths(inputs, out_dir):
    """OUT_DIR/<stem>.json per input. \raises ValueError when two inputs share a stem (one would overwrite the other)."""
    seen = {}
    for path in inputs:
        if path.stem in seen:
            raise ValueError(f"'{seen[path.stem]}' and '{path}' would both write {out_dir / (path.stem + '.json')}")
        seen[path.stem] = path
    return [out_dir / (path.stem + ".json") for path in inputs]


def extract_file(path, out_path, classify, up, params):
    """The Dask task: one file to its planes document, written atomically. Returns (planes, extraction ms, the
    tool's warnings for it)."""
    import warnings
    import roomscan
    with warnings.catch_warnings():  # (returned instead: a worker would show each kind only once)
        warnings.simplefilter("ignore", RuntimeWarning)
        result = roomscan.extract_planes(roomscan.read_pcd(path), classify=classify, up=up, **params)
    partial = f"{out_path}.part{os.getpid()}"
    with open(partial, "w") as f:
        f.write(result.to_json())
    os.replace(partial, out_path)
    return len(result), result.timing_ms["total"], result.warnings


def make_client(args):
    from distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    if not args.processes:  # (the workers' own "Compute Failed" report would repeat each error line)
        logging.getLogger("distributed.worker").setLevel(logging.ERROR)
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=args.processes,
                           dashboard_address=None)
    return Client(cluster), cluster


def run(args):
    """\return the number of files that failed"""
    classify, up, params = args.classify, parse_up(args.up), parse_params(args.param)
    import roomscan  # (refuse bad parameters here, before any task starts)
    unknown = [name for name in params if name not in roomscan.PARAMETERS]
    if unknown:
        raise ValueError(f"unknown --param {', '.join(unknown)} (known: {', '.join(roomscan.PARAMETERS)})")
    inputs = sorted(p for p in args.in_dir.rglob("*.pcd") if p.is_file())
    if not inputs:
        raise ValueError(f"no *.pcd under '{args.in_dir}'")
    outputs = output_paths(inputs, args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    from distributed import as_completed
    t0 = time.monotonic()
    client, cluster = make_client(args)
    failed = 0
    try:
        # (one map() sends the task function once; a submit() per file would serialise it for each)
        futures = dict(zip(client.map(extract_file, [str(p) for p in inputs], [str(o) for o in outputs],
                                      classify=classify, up=up, params=params, pure=False), inputs))
        for done, future in enumerate(as_completed(futures), 1):
            path = futures[future]
            try:
                planes, ms, warnings = future.result()
                print(f"[{done}/{len(inputs)}] {path}: {planes} planes in {ms:.1f} ms", file=sys.stderr)
                for text in warnings:  # (this script's --up is the hint's way to give up)
                    text = text.replace("give up=(x, y, z)", "give --up x,y,z")
                    print(f"[{done}/{len(inputs)}] {path}: warning: {text}", file=sys.stderr)
            except Exception as e:  # (the task's own error, as the tool would print it)
                failed += 1
                print(f"[{done}/{len(inputs)}] {path}: error: {e}", file=sys.stderr)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"{len(inputs) - failed} of {len(inputs)} files extracted in {time.monotonic() - t0:.1f} s"
          + (f"; {failed} failed" if failed else ""), file=sys.stderr)
    return failed


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        return 1 if run(args) else 0
    except (ValueError, OSError) as e:
        print(f"batch_dask.py: error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"batch_dask.py: error: {e} (set PYTHONPATH=build/python, or cmake --install the roomscan module; "
              f"Dask: apt-get install python3-dask python3-distributed)", file=sys.stderr)
        return 2


if __name__ == "__main__":
    status = main()
    # Everything is written and closed by now; the interpreter's teardown of Dask's ~600 modules would add a tenth
    # of a second (about 8 % of a 20-file batch here) and changes nothing on disk.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
