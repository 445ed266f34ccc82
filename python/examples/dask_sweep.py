"""A sharded evaluation on a Dask cluster: each task runs one shard through the Python
package (`anteumbler.evaluate(..., shard=(k, n))`), then the shard folders are merged into
the report an unsharded `anteumbler evaluate` writes.

Here the cluster is a `LocalCluster` (2 worker processes by default). On Slurm or PBS, make
the cluster with dask-jobqueue instead and keep the rest, with --work on a file system
every node sees:

    from dask_jobqueue import SLURMCluster
    cluster = SLURMCluster(cores=2, memory="4GB", walltime="01:00:00")
    cluster.scale(jobs=8)

Run:  python dask_sweep.py --out report --quick
"""
import argparse
import pathlib

from dask.distributed import Client, LocalCluster

import anteumbler as au


def run_shard(out: str, k: int, n: int, opts: dict) -> str:
    """One shard (runs on a worker; the GIL is released while it computes)."""
    au.evaluate(out, shard=(k, n), **opts)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="merged report folder")
    ap.add_argument("--work", help="shard folders (default: OUT.shards)")
    ap.add_argument("--shards", type=int, help="default: one per unit")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeats", type=int)
    ap.add_argument("--only", default="", help="comma-separated experiment ids")
    ap.add_argument("--side-by-side", help="comma-separated ids, or none")
    args = ap.parse_args()
    opts = dict(quick=args.quick, seed=args.seed, repeats=args.repeats,
                only=[s for s in args.only.split(",") if s])
    if args.side_by_side:
        opts["side_by_side"] = args.side_by_side.split(",")
    units = au.list_units(**opts)
    n = args.shards or len(units)
    work = pathlib.Path(args.work or args.out + ".shards")
    work.mkdir(parents=True, exist_ok=True)
    dirs = [str(work / f"shard-{k}-of-{n}") for k in range(1, n + 1)]
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True) as cluster, \
            Client(cluster) as client:
        futures = [client.submit(run_shard, d, k, n, opts, pure=False)
                   for k, d in enumerate(dirs, start=1)]
        done = client.gather(futures)
    au.merge(done, args.out)
    print(f"merged {n} shards ({len(units)} units) into {args.out}")


if __name__ == "__main__":
    main()
