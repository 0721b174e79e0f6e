"""Loading a large URDF: a 6-joint arm plus N links outside the chain (issue 10, item 13).

Usage: ``python benchmarks/urdf_load.py [--links 250000] [--repeats 3] [--quick]``

Writes a valid URDF (the UR5 chain of the built-in model, then N links each hung off the base
by a fixed joint, about 28 MB for N = 250,000) and loads it in a fresh process with
``Robot.from_urdf(path, tip="tool0")``, reporting the wall time of the call and the process's
peak resident memory (``ru_maxrss``) before and after (the CPU time is less sensitive to
other processes on shared cores). Targets: < 5 s and < 300 MB. ``--quick``: one load of 100,000 links.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import add_output_args, output_path
from dlsik.bench.results import Results

CHILD = r"""
import resource, sys, time
import dlsik
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
t0, c0 = time.perf_counter(), time.process_time()
robot = dlsik.Robot.from_urdf(sys.argv[1], tip="tool0")
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{wall:.3f} {cpu:.3f} {before:.1f} {after:.1f} {robot.dof}")
"""


def write_urdf(path: Path, links: int) -> None:
    """UR5 chain (DH values of the built-in model as xyz/rpy origins) plus ``links`` extra links."""
    chain = [
        ("shoulder_pan_joint", "base_link", "shoulder_link", "0 0 0.089159", "0 0 0", "0 0 1"),
        ("shoulder_lift_joint", "shoulder_link", "upper_arm_link", "0 0.13585 0", "0 1.5708 0", "0 1 0"),
        ("elbow_joint", "upper_arm_link", "forearm_link", "0 -0.1197 0.425", "0 0 0", "0 1 0"),
        ("wrist_1_joint", "forearm_link", "wrist_1_link", "0 0 0.39225", "0 1.5708 0", "0 1 0"),
        ("wrist_2_joint", "wrist_1_link", "wrist_2_link", "0 0.093 0", "0 0 0", "0 0 1"),
        ("wrist_3_joint", "wrist_2_link", "wrist_3_link", "0 0 0.09465", "0 0 0", "0 1 0"),
    ]
    with path.open("w") as f:
        f.write('<?xml version="1.0"?>\n<robot name="big">\n<link name="base_link"/>\n')
        for name, parent, child, xyz, rpy, axis in chain:
            f.write(f'<link name="{child}"/>\n<joint name="{name}" type="revolute"><parent link="{parent}"/>'
                    f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
                    '<limit lower="-6.28" upper="6.28" velocity="3.15" effort="150"/></joint>\n')
        f.write('<link name="tool0"/><joint name="tool_fixed" type="fixed"><parent link="wrist_3_link"/>'
                '<child link="tool0"/><origin xyz="0 0.0823 0"/></joint>\n')
        for i in range(links):
            f.write(f'<link name="extra{i}"/><joint name="extra_joint{i}" type="fixed"><parent link="base_link"/>'
                    f'<child link="extra{i}"/></joint>\n')
        f.write("</robot>\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--links", type=int, default=None, help="links outside the chain (250,000; 100,000 quick)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="one load of a 100,000-link file")
    add_output_args(parser)
    args = parser.parse_args()
    repeats = 1 if args.quick else args.repeats
    if args.links is None:
        args.links = 100_000 if args.quick else 250_000
    res = Results("urdf_load", args.quick, dists=("dlsik", "lxml"))
    loads = []
    import lxml.etree

    import dlsik

    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    print(f"versions: python {platform.python_version()}, lxml {lxml.etree.__version__}, dlsik {dlsik.__version__}")
    print(f"load average: {os.getloadavg()}")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.urdf"
        write_urdf(path, args.links)
        print(f"file: {args.links} links outside the chain, {path.stat().st_size / 1e6:.1f} MB")
        res.figures["file_mb"] = path.stat().st_size / 1e6
        for _ in range(repeats):
            out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True)
            wall, cpu, before, after, dof = out.stdout.split()
            print(f"from_urdf: {float(wall):.2f} s wall, {float(cpu):.2f} s CPU; peak RSS {float(before):.0f} MB after import dlsik, "
                  f"{float(after):.0f} MB after loading (dof {dof}); targets < 5 s, < 300 MB")
            loads.append({"wall_s": float(wall), "cpu_s": float(cpu), "rss_import_mb": float(before),
                          "rss_after_mb": float(after)})
    res.figures.update(links=args.links, loads=loads)
    res.check("from_urdf_s", min(x["wall_s"] for x in loads), better="lower", unit="s",
              what=f"Robot.from_urdf of a UR5 + {args.links} links, wall clock, least of {repeats} (target < 5 s)")
    res.check("from_urdf_cpu_s", min(x["cpu_s"] for x in loads), better="lower", unit="s",
              what="the same, CPU time of the process (less sensitive to other processes)")
    res.check("peak_rss_mb", max(x["rss_after_mb"] for x in loads), better="lower", unit="MB",
              what="peak resident memory after loading (target < 300 MB)")
    res.write(output_path(args, "urdf_load"))


if __name__ == "__main__":
    main()
