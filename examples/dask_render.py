"""Render a directory of models on a Dask cluster with lumen_render.

Each model is one task: ``lumen_render.batch([path], outdir, ...)`` renders
its views (one thread per task; nothing is shared between tasks but the
output directory) and returns its report lines, which the client gathers.

    python examples/dask_render.py MODELS OUTDIR                 # a LocalCluster
    python examples/dask_render.py MODELS OUTDIR --scheduler tcp://host:8786

The same code runs on a LocalCluster (the test uses 2 workers) and on a
real cluster given its scheduler's address; the workers need the package
(``pip install lumen-render``) and the models and OUTDIR on a shared path.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

import lumen_render


def find_models(root: str | os.PathLike[str]) -> list[str]:
    """Every file under ``root`` with an extension lumen reads, sorted."""
    exts = {"." + e for e in lumen_render.INPUT_EXTENSIONS}
    return sorted(
        str(p) for p in Path(root).rglob("*") if p.is_file() and p.suffix.lower() in exts
    )


def render_model(path: str, outdir: str, views: int, size: tuple[int, int], depth: str | None) -> list[dict[str, Any]]:
    """One task: every view of one model; its report lines. Each task writes
    its own report file, so that tasks never share a file."""
    name = Path(path).name
    return lumen_render.batch(
        [path],
        outdir,
        size=size,
        views=views,
        depth=depth,
        threads=1,
        report=os.path.join(outdir, f".report-{os.getpid()}-{name}.jsonl"),
    )


def render_directory(client, root: str, outdir: str, views: int = 8, size: tuple[int, int] = (512, 512), depth: str | None = "npy") -> list[dict[str, Any]]:
    """Renders every model under ``root`` on ``client``'s cluster and returns
    all report lines (one per view; a model that fails gives error lines,
    never an exception)."""
    os.makedirs(outdir, exist_ok=True)
    models = find_models(root)
    futures = client.map(render_model, models, outdir=outdir, views=views, size=size, depth=depth, pure=False)
    return [line for lines in client.gather(futures) for line in lines]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models")
    ap.add_argument("outdir")
    ap.add_argument("--scheduler", help="a Dask scheduler address; default: a LocalCluster")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--views", type=int, default=8)
    ap.add_argument("--size", type=int, default=512)
    args = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        client = Client(args.scheduler)
    else:
        client = Client(LocalCluster(n_workers=args.workers, threads_per_worker=1))
    with client:
        lines = render_directory(client, args.models, args.outdir, args.views, (args.size, args.size))
    failed = [line for line in lines if line["status"] == "error"]
    print(f"{len(lines)} outputs, {len(failed)} failed")
    for line in failed:
        print(f"  {line['file']}: {line['error']}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
