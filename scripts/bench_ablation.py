#!/usr/bin/env python3
"""Ablation of the energy's terms and levels: `bundlekit reconstruct` on each
sequence with the defaults and with one term or level switched (--set), each
evaluated by `bundlekit eval` (TUM ATE/RPE; mesh accuracy against
SEQUENCE/gt_mesh.ply when it exists, the mesh mapped by the ATE alignment).

Usage:
  bench_ablation.py SEQUENCE... --out DIR [--bundlekit build/bundlekit]
                    [--variants default,no_refine,...] [--threads 2]

One table per metric to stdout (rows: variants, columns: sequences; the
change against `default` in brackets), the numbers to DIR/ablation.json.
A run that finished before (DIR/SEQ/VARIANT.done) is reused, not repeated:
remove DIR for a fresh measurement.
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_peers import evaluate, pick  # noqa: E402

# name -> (what it tests, --set arguments)
VARIANTS = {
    "default": ("shipped defaults", []),
    "no_refine": ("no final all-frame refinement", ["refine.enabled=false"]),
    "refine_no_color": ("refinement without the colour term",
                        ["refine.color_weight=0"]),
    "refine_no_depth": ("refinement without the dense depth term",
                        ["refine.depth_weight=0"]),
    "refine_plain_keypoints": ("refinement keypoints not noise-whitened",
                               ["refine.sparse_noise_aware=false"]),
    "refine_160": ("refinement coarse to fine, 80x60 then 160x120",
                   ["refine.dense_level_widths=[80,160]",
                    "refine.dense_level_strides=[2,4]"]),
    "chunk_global_no_dense": ("chunk and global solves keypoints only",
                              ["local.dense=false", "global.dense=false"]),
    "chunk_global_color": ("colour term in the chunk and global solves",
                           ["local.color_weight=0.1",
                            "global.color_weight=0.1"]),
    "no_depth_timing": ("no depth/colour time compensation",
                        ["frames.depth_timing.compensate=false"]),
}


def run(args, seq, variant, out):
    target = os.path.join(out, variant)
    cmd = [args.bundlekit, "reconstruct", seq, "--out", target, "--quiet",
           "--threads", str(args.threads)]
    if os.path.exists(os.path.join(seq, "camera.yaml")):
        cmd += ["--camera", os.path.join(seq, "camera.yaml")]
    for setting in VARIANTS[variant][1]:
        cmd += ["--set", setting]
    done = target + ".done"  # "rc wall_s" of a finished run: reused
    if os.path.exists(done):
        rc, wall = open(done).read().split()
        rc, wall = int(rc), float(wall)
    else:
        start = time.time()
        with open(target + ".log", "w") as log:
            rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
        wall = time.time() - start
        with open(done, "w") as f:
            f.write("%d %.3f\n" % (rc, wall))
    row = {"variant": variant, "rc": rc, "wall_s": wall}
    trajectory = os.path.join(target, "trajectory.txt")
    if rc == 0 and os.path.exists(trajectory):
        row["eval"] = evaluate(args.bundlekit, seq, trajectory,
                               os.path.join(target, "mesh.ply"))
    return row


def metric(row, name):
    e = row.get("eval", {})
    if name == "ate_mm":
        return 1000 * pick(e, "ate", "rmse")
    if name == "mesh_mm":
        return 1000 * pick(e, "mesh", "accuracy", "mean")
    for rpe in e.get("rpe", []):
        if rpe.get("unit") == "f" and rpe.get("delta") == 1.0:
            return 1000 * pick(rpe, "translation", "rmse")
    return float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sequences", nargs="+", metavar="SEQUENCE")
    parser.add_argument("--out", required=True)
    parser.add_argument("--bundlekit", default="build/bundlekit")
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    args.bundlekit = os.path.abspath(args.bundlekit)
    variants = args.variants.split(",")
    for v in variants:
        if v not in VARIANTS:
            parser.error("unknown variant '%s'; known: %s" %
                         (v, ", ".join(VARIANTS)))
    if "default" not in variants:
        variants.insert(0, "default")
    root = os.path.abspath(args.out)
    results = {}
    for sequence in args.sequences:
        seq = os.path.abspath(sequence)
        name = os.path.basename(seq.rstrip("/"))
        out = os.path.join(root, name)
        os.makedirs(out, exist_ok=True)
        results[name] = {}
        for v in variants:
            results[name][v] = run(args, seq, v, out)
            print("%s %s: ATE %.3f mm (%.0f s)" %
                  (name, v, metric(results[name][v], "ate_mm"),
                   results[name][v]["wall_s"]), file=sys.stderr)
    with open(os.path.join(root, "ablation.json"), "w") as f:
        json.dump(results, f, indent=1)
    names = list(results)
    for title, key in (("ATE RMSE, mm", "ate_mm"),
                       ("RPE per frame, translation RMSE, mm", "rpe_mm"),
                       ("mesh accuracy mean, mm", "mesh_mm")):
        print("\n%s\n" % title)
        print("| variant | " + " | ".join(names) + " |")
        print("|---|" + "---|" * len(names))
        for v in variants:
            cells = []
            for n in names:
                value = metric(results[n][v], key)
                base = metric(results[n]["default"], key)
                cell = "%.3f" % value
                if v != "default" and base == base and base > 0:
                    cell += " (%+.0f %%)" % (100 * (value / base - 1))
                if results[n][v]["rc"] != 0:
                    cell = "failed (rc %d)" % results[n][v]["rc"]
                cells.append(cell)
            print("| %s: %s | %s |" % (v, VARIANTS[v][0], " | ".join(cells)))
    return 0 if all(r["rc"] == 0 for s in results.values()
                    for r in s.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
