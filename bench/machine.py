"""What the benchmark scripts (compare-lammps, scaling) print about where they ran."""
import os
import subprocess


def machine_and_tree():
    """The CPU model and widest vector extension, and the commit timed: the
    ratio differs between machines (docs/performance.md), so every
    summary says where and what it measured."""
    model, flags = "unknown CPU", set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                if key.strip() == "model name" and model == "unknown CPU":
                    model = value.strip()
                elif key.strip() == "flags" and not flags:
                    flags = set(value.split())
    except OSError:
        pass
    simd = "AVX-512" if "avx512f" in flags else ("AVX2" if "avx2" in flags else "no AVX2")
    tree = "unknown commit"
    try:  # the checkout this script is in, wherever it is run from; no git is no error
        r = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True,
                           cwd=os.path.dirname(os.path.abspath(__file__)))
        if r.returncode == 0 and r.stdout.strip():
            tree = r.stdout.strip()
    except OSError:
        pass
    return f"{model} ({simd})", tree
