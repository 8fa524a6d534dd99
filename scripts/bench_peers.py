#!/usr/bin/env python3
"""Peer benchmark: Open3D's reconstruction system and bundlekit on one sequence.

Usage (scripts/bench_peers.sh installs the Debian packages first):
  bench_peers.py SEQUENCE... --out DIR [--bundlekit build/bundlekit]
                 [--depth-scale 5000] [--skip-open3d] [--skip-bundlekit]
                 [--bundlekit-arg=--set --bundlekit-arg=key=value ...]

SEQUENCE is a TUM-layout folder (rgb.txt, depth.txt, groundtruth.txt; a
`bundlekit synth` output also has camera.yaml and gt_mesh.ply). Open3D runs
its own examples/reconstruction_system (Debian python3-open3d) with its
default config (only path_dataset, path_intrinsic and depth_scale are set):
--make --register --refine --integrate. Both trajectories are evaluated by
`bundlekit eval` (TUM ATE/RPE), meshes against gt_mesh.ply when it exists;
wall and CPU time (user + sys of the process tree) and peak RSS (largest
single process, getrusage) come from /usr/bin/time. One table goes to
stdout (one row per sequence and system; several sequences each get a
sub-folder of DIR), the numbers to DIR/bench.json.

Open3D 0.16's opencv_pose_estimation.py fails with numpy >= 1.24 (it
assigns [t[0], t[1], t[2]] of a (3, 1) t_approx, three (1,)-arrays, into a
3-vector). The patch below does not copy their code: a sitecustomize.py on
PYTHONPATH (so that it also runs in their joblib worker processes) imports
their module and wraps estimate_3D_transform so that t_approx, still (3, 1)
for their np.tile, gives numbers for t[k]; run_system.py runs unchanged.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

O3D_SYSTEM = "/usr/lib/python3/dist-packages/open3d/examples/reconstruction_system"

# Installed as sitecustomize.py on PYTHONPATH, so that it runs in every
# interpreter of the run: their make_fragments runs its fragments in joblib
# worker processes, which import opencv_pose_estimation afresh.
PATCH = r'''
import os, sys
_system = os.environ.get("BENCH_PEERS_O3D_SYSTEM")
if _system:
    sys.path.insert(0, _system)
    import numpy as np
    import opencv_pose_estimation as ope

    class _Column(np.ndarray):
        """A (3, 1) translation whose t[k] is a number, as numpy < 1.24 let
        their `Transform_good[:3, 3] = [t[0], t[1], t[2]]` treat it."""
        def __getitem__(self, key):
            value = super().__getitem__(key)
            if isinstance(key, (int, np.integer)) and self.shape[1:] == (1,):
                return value.view(np.ndarray).item()
            return value

    _estimate = ope.estimate_3D_transform

    def _estimate_column(s, t):
        R, t_approx = _estimate(s, t)
        return R, np.asarray(t_approx).view(_Column)

    ope.estimate_3D_transform = _estimate_column
'''


def read_list(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            stamp, name = line.split()[:2]
            rows.append((float(stamp), name))
    return rows


def associate(seq, max_difference=0.02):
    """(colour stamp, colour path, depth path) per colour image with a depth."""
    rgb = read_list(os.path.join(seq, "rgb.txt"))
    depth = read_list(os.path.join(seq, "depth.txt"))
    pairs = []
    used = set()
    for stamp, name in rgb:
        best = min(range(len(depth)), key=lambda k: abs(depth[k][0] - stamp))
        if abs(depth[best][0] - stamp) <= max_difference and best not in used:
            used.add(best)
            pairs.append((stamp, os.path.join(seq, name),
                          os.path.join(seq, depth[best][1])))
    return pairs


def read_camera(seq, first_color):
    """fx fy cx cy width height: camera.yaml, else the TUM freiburg1/2/3
    values by the folder name, else the PrimeSense default."""
    path = os.path.join(seq, "camera.yaml")
    if os.path.exists(path):
        values = {}
        with open(path) as f:
            for line in f:
                m = re.match(r"\s*(\w+):\s*([-0-9.eE+]+)", line)
                if m:
                    values[m.group(1)] = float(m.group(2))
        return (values["fx"], values["fy"], values["cx"], values["cy"],
                int(values["width"]), int(values["height"]))
    name = os.path.basename(os.path.abspath(seq))
    presets = {"fr1": (517.3, 516.5, 318.6, 255.3),
               "fr2": (520.9, 521.0, 325.1, 249.7),
               "fr3": (535.4, 539.2, 320.1, 247.6)}
    for key, k in presets.items():
        if key in name or "freiburg" + key[2] in name:
            return k + (640, 480)
    return (525.0, 525.0, 319.5, 239.5, 640, 480)


def timed(cmd, log_path, cwd=None, env=None):
    """Runs cmd under /usr/bin/time -v; returns (rc, wall_s, cpu_s, rss_mb)."""
    time_path = log_path + ".time"
    with open(log_path, "w") as log:
        rc = subprocess.call(["/usr/bin/time", "-v", "-o", time_path] + cmd,
                             stdout=log, stderr=subprocess.STDOUT, cwd=cwd,
                             env=env)
    text = open(time_path).read() if os.path.exists(time_path) else ""

    def field(pattern, default=float("nan")):
        m = re.search(pattern, text)
        return m.group(1) if m else default

    wall = field(r"Elapsed \(wall clock\) time.*: ([0-9:.]+)", "nan")
    seconds = 0.0
    if wall != "nan":
        for part in wall.split(":"):
            seconds = seconds * 60 + float(part)
    else:
        seconds = float("nan")
    cpu = float(field(r"User time \(seconds\): ([0-9.]+)")) + float(
        field(r"System time \(seconds\): ([0-9.]+)"))
    rss = float(field(r"Maximum resident set size \(kbytes\): ([0-9]+)")) / 1024
    return rc, seconds, cpu, rss


def read_log_poses(path):
    poses = []
    with open(path) as f:
        lines = [l.split() for l in f if l.strip()]
    for k in range(0, len(lines) - 4, 5):
        m = [[float(x) for x in lines[k + 1 + r]] for r in range(4)]
        poses.append(m)
    return poses


def matrix_to_tum(stamp, m):
    import math
    r = [row[:3] for row in m[:3]]
    t = [m[0][3], m[1][3], m[2][3]]
    trace = r[0][0] + r[1][1] + r[2][2]
    if trace > 0:
        s = 0.5 / math.sqrt(trace + 1.0)
        w, x = 0.25 / s, (r[2][1] - r[1][2]) * s
        y, z = (r[0][2] - r[2][0]) * s, (r[1][0] - r[0][1]) * s
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        w, x = (r[2][1] - r[1][2]) / s, 0.25 * s
        y, z = (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s
    elif r[1][1] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2])
        w, x = (r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s
        y, z = 0.25 * s, (r[1][2] + r[2][1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1])
        w, x = (r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s
        y, z = (r[1][2] + r[2][1]) / s, 0.25 * s
    return "%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f" % (stamp, t[0], t[1], t[2],
                                                        x, y, z, w)


def evaluate(bundlekit, seq, trajectory, mesh):
    cmd = [bundlekit, "eval", "--gt", os.path.join(seq, "groundtruth.txt"),
           "--est", trajectory, "--json"]
    gt_mesh = os.path.join(seq, "gt_mesh.ply")
    if mesh and os.path.exists(mesh) and os.path.exists(gt_mesh):
        cmd += ["--mesh", mesh, "--gt-mesh", gt_mesh]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": (out.stderr or out.stdout).strip()[-300:]}
    return json.loads(out.stdout)


def pick(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return float("nan")
        d = d[k]
    return d


def run_open3d(args, seq, out):
    data = os.path.join(out, "open3d_data")
    shutil.rmtree(data, ignore_errors=True)
    os.makedirs(os.path.join(data, "color"))
    os.makedirs(os.path.join(data, "depth"))
    pairs = associate(seq)
    for k, (_, color, depth) in enumerate(pairs):
        os.symlink(os.path.abspath(color),
                   os.path.join(data, "color", "%06d.png" % k))
        os.symlink(os.path.abspath(depth),
                   os.path.join(data, "depth", "%06d.png" % k))
    fx, fy, cx, cy, w, h = read_camera(seq, pairs[0][1])
    intrinsic = os.path.join(data, "intrinsic.json")
    with open(intrinsic, "w") as f:
        json.dump({"width": w, "height": h,
                   "intrinsic_matrix": [fx, 0, 0, 0, fy, 0, cx, cy, 1]}, f)
    config = os.path.join(data, "config.json")
    with open(config, "w") as f:
        json.dump({"name": "bench_peers", "path_dataset": data + "/",
                   "path_intrinsic": intrinsic,
                   "depth_scale": args.depth_scale}, f, indent=1)
    site = os.path.join(out, "open3d_site")
    os.makedirs(site, exist_ok=True)
    with open(os.path.join(site, "sitecustomize.py"), "w") as f:
        f.write(PATCH)
    env = dict(os.environ, PYTHONPATH=site, BENCH_PEERS_O3D_SYSTEM=O3D_SYSTEM)
    rc, wall, cpu, rss = timed(
        [sys.executable, os.path.join(O3D_SYSTEM, "run_system.py"), "--config",
         config, "--make", "--register", "--refine", "--integrate"],
        os.path.join(out, "open3d.log"), cwd=data, env=env)
    row = {"system": "open3d", "rc": rc, "wall_s": wall, "cpu_s": cpu,
           "rss_mb": rss, "frames": len(pairs)}
    log = os.path.join(data, "scene", "trajectory.log")
    if rc != 0 or not os.path.exists(log):
        row["error"] = "see " + os.path.join(out, "open3d.log")
        return row
    poses = read_log_poses(log)
    tum = os.path.join(out, "open3d_trajectory.txt")
    with open(tum, "w") as f:
        for (stamp, _, _), m in zip(pairs, poses):
            f.write(matrix_to_tum(stamp, m) + "\n")
    row["eval"] = evaluate(args.bundlekit, seq, tum,
                           os.path.join(data, "scene", "integrated.ply"))
    return row


def run_bundlekit(args, seq, out):
    target = os.path.join(out, "bundlekit")
    cmd = [args.bundlekit, "reconstruct", seq, "--out", target, "--quiet"]
    if os.path.exists(os.path.join(seq, "camera.yaml")):
        cmd += ["--camera", os.path.join(seq, "camera.yaml")]
    cmd += args.bundlekit_arg
    rc, wall, cpu, rss = timed(cmd, os.path.join(out, "bundlekit.log"))
    row = {"system": "bundlekit", "rc": rc, "wall_s": wall, "cpu_s": cpu,
           "rss_mb": rss}
    trajectory = os.path.join(target, "trajectory.txt")
    if rc != 0 or not os.path.exists(trajectory):
        row["error"] = "see " + os.path.join(out, "bundlekit.log")
        return row
    row["eval"] = evaluate(args.bundlekit, seq, trajectory,
                           os.path.join(target, "mesh.ply"))
    return row


def speed_of(seq):
    """Peak speeds of the ground truth (m/s, deg/s) from the scene.json of
    `bundlekit synth`, else None."""
    path = os.path.join(seq, "scene.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        trajectory = json.load(f).get("trajectory", {})
    if "peak_speed_m_s" not in trajectory or "peak_rate_deg_s" not in trajectory:
        return None
    return trajectory["peak_speed_m_s"], trajectory["peak_rate_deg_s"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sequences", nargs="+", metavar="SEQUENCE")
    parser.add_argument("--out", required=True)
    parser.add_argument("--bundlekit", default="build/bundlekit")
    parser.add_argument("--depth-scale", type=float, default=5000.0,
                        help="depth PNG units per metre (TUM and synth: 5000)")
    parser.add_argument("--skip-open3d", action="store_true")
    parser.add_argument("--skip-bundlekit", action="store_true")
    parser.add_argument("--bundlekit-arg", action="append", default=[],
                        help="extra reconstruct argument (repeatable)")
    args = parser.parse_args()
    args.bundlekit = os.path.abspath(args.bundlekit)
    root = os.path.abspath(args.out)
    os.makedirs(root, exist_ok=True)
    results = []
    for sequence in args.sequences:
        seq = os.path.abspath(sequence)
        # One sub-folder per sequence when there are several.
        out = root if len(args.sequences) == 1 else os.path.join(
            root, os.path.basename(seq.rstrip("/")))
        os.makedirs(out, exist_ok=True)
        rows = []
        if not args.skip_open3d:
            rows.append(run_open3d(args, seq, out))
        if not args.skip_bundlekit:
            rows.append(run_bundlekit(args, seq, out))
        results.append({"sequence": seq, "speed": speed_of(seq), "rows": rows})
    with open(os.path.join(root, "bench.json"), "w") as f:
        json.dump({"results": results}, f, indent=1)
    header = ("sequence", "system", "ATE cm", "RPE mm/f", "RPE deg/f",
              "mesh acc mm", "compl %", "wall s", "CPU s", "peak RSS MB")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for result in results:
        name = os.path.basename(result["sequence"])
        if result["speed"]:
            name += " (peak %.2f m/s, %.0f deg/s)" % tuple(result["speed"])
        for row in result["rows"]:
            e = row.get("eval", {})
            per_frame = {}
            for rpe in e.get("rpe", []):
                if rpe.get("unit") == "f" and rpe.get("delta") == 1.0:
                    per_frame = rpe
            cells = [name, row["system"],
                     "%.3f" % (100 * pick(e, "ate", "rmse")),
                     "%.3f" % (1000 * pick(per_frame, "translation", "rmse")),
                     "%.4f" % pick(per_frame, "rotation_deg", "rmse"),
                     "%.2f" % (1000 * pick(e, "mesh", "accuracy", "mean")),
                     "%.1f" % (100 * pick(e, "mesh", "completeness")),
                     "%.1f" % row["wall_s"], "%.1f" % row["cpu_s"],
                     "%.0f" % row["rss_mb"]]
            if "error" in row:
                cells[2] = "failed (%s)" % row["error"]
            elif "error" in e:
                cells[2] = "eval failed (%s)" % e["error"]
            print("| " + " | ".join(cells) + " |")
    print("mesh columns: each mesh mapped into the ground truth's frame by the "
          "alignment of its trajectory's views (bundlekit eval)")
    return 0 if all(r.get("rc", 1) == 0
                    for result in results for r in result["rows"]) else 1


if __name__ == "__main__":
    sys.exit(main())
