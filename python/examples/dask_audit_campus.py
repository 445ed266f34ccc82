"""A ten-floor campus audited on a Dask cluster: every floor's APs are split into shards,
each shard is one task (`anteumbler.audit(..., shard=(k, n))`), and each floor's shard
folders are merged into the report an unsharded `anteumbler audit` writes.

A floor is a scene and its AP file (`--floor NAME=SCENE.gltf:APS.toml`, repeated), or a
scenario (`--floor NAME=floor`). Without `--floor` the campus is ten copies of the built-in
generated floor, audited with seeds 1..10: the same building, other noise and SLAM draws,
which is enough to see the cluster work. Memory stays bounded per worker: a task holds one
floor's scene and tracer and one AP's captures at a time.

On Slurm or PBS make the cluster with dask-jobqueue instead and keep the rest, with --work
on a file system every node sees:

    from dask_jobqueue import SLURMCluster
    cluster = SLURMCluster(cores=2, memory="4GB", walltime="01:00:00")
    cluster.scale(jobs=10)

Run:  python dask_audit_campus.py --out campus --quick --shards 4
"""
import argparse
import json
import pathlib

from dask.distributed import Client, LocalCluster

import anteumbler as au


def run_shard(out: str, k: int, n: int, building: dict, opts: dict) -> str:
    """One shard of one floor (runs on a worker; the GIL is released while it computes)."""
    au.audit(out, shard=(k, n), **building, **opts)
    return out


def parse_floor(text: str) -> tuple[str, dict]:
    name, _, spec = text.partition("=")
    if ":" in spec:
        scene, _, aps = spec.partition(":")
        return name, dict(scene=scene, aps=aps)
    return name, dict(scenario=spec or "floor")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="folder of the floors' reports")
    ap.add_argument("--work", help="shard folders (default: OUT.shards)")
    ap.add_argument("--floor", action="append", default=[],
                    help="NAME=SCENE:APS.toml or NAME=SCENARIO (repeat per floor)")
    ap.add_argument("--shards", type=int, default=4, help="shards per floor")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    floors = [parse_floor(f) for f in args.floor] or [
        (f"floor{i:02d}", dict(scenario="floor", seed=i)) for i in range(1, 11)]
    work = pathlib.Path(args.work or args.out + ".shards")
    out = pathlib.Path(args.out)
    n = args.shards
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True) as cluster, \
            Client(cluster) as client:
        tasks = {}
        for name, building in floors:
            opts = dict(quick=args.quick)
            if "seed" in building:
                opts["seed"] = building.pop("seed")
            dirs = [str(work / name / f"shard-{k}-of-{n}") for k in range(1, n + 1)]
            tasks[name] = [client.submit(run_shard, d, k, n, building, opts, pure=False)
                           for k, d in enumerate(dirs, start=1)]
        for name, futures in tasks.items():
            au.merge(client.gather(futures), out / name)
            report = json.loads((out / name / "audit.json").read_text())
            flagged = [f"{a['id']}#{x['index'] + 1}" for a in report["aps"]
                       for x in a["antennas"] if x["flagged"]]
            print(f"{name}: {len(report['aps'])} APs, route {report['route_m']:.0f} m, "
                  f"flagged {', '.join(flagged) or 'none'}")


if __name__ == "__main__":
    main()
