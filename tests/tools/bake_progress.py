#!/usr/bin/env python3
"""rtmesh bake's progress and stage times (issue 14).

On a terminal, stderr shows the stage and charts done / total; with --json, or
when stderr is not a terminal, it stays quiet. The --json stage times add up
to the total. usage: bake_progress.py RTMESH MESH OUT_DIR
"""
import json
import os
import pty
import subprocess
import sys


def run_with_tty_stderr(cmd):
    """Runs cmd with stderr on a pseudo-terminal; returns (rc, stdout, stderr text)."""
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    err = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the child closed its side
            break
        if not chunk:
            break
        err += chunk
    out = p.stdout.read()
    rc = p.wait()
    os.close(master)
    return rc, out.decode(), err.decode(errors="replace")


def main():
    rtmesh, mesh, out_dir = sys.argv[1:4]
    os.makedirs(out_dir, exist_ok=True)
    out = os.path.join(out_dir, "progress.gltf")
    failures = []

    # stderr not a terminal: quiet.
    p = subprocess.run([rtmesh, "bake", mesh, "-o", out, "--force"], capture_output=True, text=True)
    if p.returncode != 0:
        failures.append(f"bake failed: {p.stderr}")
    if p.stderr.strip():
        failures.append(f"stderr is a pipe, yet the bake printed: {p.stderr[:200]!r}")

    # A terminal: the stages and charts done / total.
    rc, _, err = run_with_tty_stderr([rtmesh, "bake", mesh, "-o", out, "--force"])
    if rc != 0:
        failures.append(f"bake on a tty failed: {err}")
    for want in ("weld", "charts ", "removal order"):
        if want not in err:
            failures.append(f"tty progress lacks {want!r}: {err[:300]!r}")
    if "/" not in err.split("charts ", 1)[-1][:20]:
        failures.append(f"tty progress shows no charts done/total: {err[:300]!r}")

    # A terminal with --json: quiet, and the stages add up to the total.
    rc, stdout, err = run_with_tty_stderr([rtmesh, "bake", mesh, "-o", out, "--force", "--json"])
    if rc != 0:
        failures.append(f"bake --json failed: {err}")
    if err.strip():
        failures.append(f"--json on a tty printed on stderr: {err[:200]!r}")
    try:
        d = json.loads(stdout)
        total, stages = d["seconds"], d["stages"]
        for k in ("load", "weld", "repair", "charts", "weights", "key_protection", "removal_order", "writing"):
            if k not in stages:
                failures.append(f"stage {k} missing from --json")
        s = sum(stages.values())
        if abs(s - total) > 1e-6 * max(1.0, total):
            failures.append(f"stages add up to {s}, total {total}")
        if stages.get("other", 0) > 0.1 * total + 0.05:
            failures.append(f"{stages['other']} s of {total} s outside every measured stage")
        print(f"bake_progress: total {total:.3f} s, stages {json.dumps(stages)}")
    except (ValueError, KeyError) as e:
        failures.append(f"--json output: {e}: {stdout[:200]!r}")

    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
