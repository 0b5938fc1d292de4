"""Build the sdist and wheel, install the wheel into a fresh venv outside the checkout, and run it there.

    python scripts/check_wheel.py [--keep] [--timeout 1800]

What a user who runs ``pip install genie-inr`` gets, checked end to end:

1. ``python -m build`` makes the sdist and then the wheel from the sdist (so the sdist is complete too). The wheel
   must be pure Python (``py3-none-any``) and hold every file of ``src/genie_inr`` (modules, the bundled models,
   the bunny scan, any other package data); a file missing from ``pyproject.toml``'s package-data fails here.
2. A new virtual environment in a temporary folder (not inside this checkout) gets the wheel with its ``view``
   extra, ``pip install -c constraints.txt``: the pinned CPU torch and the other pinned versions.
3. From a working folder outside the checkout, with no ``PYTHONPATH``: ``import genie_inr`` must come from the new
   venv's site-packages; ``genie-inr --version`` must print the wheel's version; ``genie-inr demo --resolution 48``
   (the whole demo, edits included, on a 48^3 grid instead of 192^3: the test scale) must write its files; and
   ``genie-inr view bunny --port 0`` must print "editor ready" and stop cleanly on SIGINT.

Each step prints its wall time; the temporary folder is removed unless ``--keep``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "genie_inr"
#: The demo's grid at test scale (the default is 192^3); every other step of the demo runs as shipped.
DEMO_RESOLUTION = 48
#: What the demo writes (genie_inr.demo): the model it used, the mesh, metrics, and the edit pictures.
DEMO_FILES = {
    "bunny.safetensors",
    "bunny.ply",
    "bunny.png",
    "metrics.json",
    "modes.png",
    "edit-in-span.png",
    "edit-squeeze.png",
    "squeezed.ply",
}


def step(name: str, t0: float) -> None:
    """Print that step ``name`` finished, with the seconds since ``t0``."""
    print(f"[check_wheel {time.perf_counter() - t0:6.1f} s] {name}", flush=True)


def run(command: list[str], cwd: Path, env: dict[str, str], timeout: float) -> str:
    """Run ``command``; return its standard output, or raise with its output when it fails."""
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        raise SystemExit(f"failed (exit {done.returncode}): {' '.join(command)}\n{done.stdout}\n{done.stderr}")
    return done.stdout


def package_files() -> set[str]:
    """Return every file of the package as a path inside the wheel (``genie_inr/...``), caches excluded."""
    return {
        p.relative_to(PACKAGE.parent).as_posix()
        for p in PACKAGE.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo")
    }


def check_wheel_contents(wheel: Path) -> None:
    """Refuse a wheel that is not pure Python or lacks a file of the package."""
    if not wheel.name.endswith("-py3-none-any.whl"):
        raise SystemExit(f"not a pure-Python wheel: {wheel.name}")
    with zipfile.ZipFile(wheel) as z:
        inside = set(z.namelist())
    missing = sorted(package_files() - inside)
    if missing:
        raise SystemExit(f"{len(missing)} package files are not in {wheel.name}: {', '.join(missing[:10])}")
    stray = sorted(n for n in inside if not n.startswith(("genie_inr/", "genie_inr-")))
    if stray:
        raise SystemExit(f"{wheel.name} holds files outside the package: {', '.join(stray[:10])}")


def start_and_stop_view(genie: Path, cwd: Path, env: dict[str, str], timeout: float) -> str:
    """Start ``genie-inr view bunny``, wait for "editor ready", stop it with SIGINT; return its output."""
    proc = subprocess.Popen(
        [str(genie), "view", "bunny", "--port", "0"],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + timeout
    lines: list[str] = []
    try:
        assert proc.stdout is not None
        while not lines or "editor ready" not in lines[-1]:
            if time.monotonic() > deadline:
                raise SystemExit("genie-inr view bunny: no 'editor ready' in time\n" + "".join(lines))
            line = proc.stdout.readline()
            if not line:
                raise SystemExit("genie-inr view bunny ended before 'editor ready'\n" + "".join(lines))
            lines.append(line)
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    output = "".join(lines) + rest
    if proc.returncode != 0 or "editor stopped (SIGINT)" not in output:
        raise SystemExit(f"genie-inr view bunny did not stop cleanly (exit {proc.returncode})\n{output}")
    return output


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder and print where it is")
    parser.add_argument("--timeout", type=float, default=1800.0, help="seconds for each step (default 1800)")
    args = parser.parse_args()

    t0 = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="genie-wheel-")).resolve()
    if tmp.is_relative_to(ROOT):
        raise SystemExit(f"the temporary folder {tmp} is inside the checkout {ROOT}; set TMPDIR elsewhere")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    try:
        dist = tmp / "dist"
        run([sys.executable, "-m", "build", "--outdir", str(dist), str(ROOT)], tmp, env, args.timeout)
        wheels, sdists = sorted(dist.glob("*.whl")), sorted(dist.glob("*.tar.gz"))
        if len(wheels) != 1 or len(sdists) != 1:
            raise SystemExit(f"expected one wheel and one sdist in {dist}, found {[p.name for p in dist.iterdir()]}")
        wheel = wheels[0]
        check_wheel_contents(wheel)
        version = wheel.name.split("-")[1]
        step(f"built {sdists[0].name} and {wheel.name} (pure Python, every package file inside)", t0)

        venv = tmp / "venv"
        run([sys.executable, "-m", "venv", str(venv)], tmp, env, args.timeout)
        python, genie = venv / "bin" / "python", venv / "bin" / "genie-inr"
        # --no-compile: the byte code of torch's thousands of modules is written on first import instead, and
        # only for the modules imported
        pip = [str(python), "-m", "pip", "install", "-q", "--no-compile", "-c", str(ROOT / "constraints.txt")]
        run([*pip, f"{wheel}[view]"], tmp, env, args.timeout)
        step(f"installed the wheel with its view extra and the pinned CPU torch into {venv}", t0)

        work = tmp / "work"
        work.mkdir()
        env["PATH"] = os.pathsep.join([str(venv / "bin"), env.get("PATH", "")])
        where = run([str(python), "-c", "import genie_inr; print(genie_inr.__file__)"], work, env, args.timeout)
        if not Path(where.strip()).is_relative_to(venv):
            raise SystemExit(f"genie_inr was imported from {where.strip()}, not from the new venv {venv}")
        printed = run([str(genie), "--version"], work, env, args.timeout).strip()
        if printed != f"genie-inr {version}":
            raise SystemExit(f"genie-inr --version printed {printed!r}; the wheel is version {version}")
        step(f"genie-inr --version: {printed} (imported from {Path(where.strip()).parent})", t0)

        demo = ["demo", "--out", "demo", "--resolution", str(DEMO_RESOLUTION)]
        run([str(genie), *demo], work, env, args.timeout)
        written = {p.name for p in (work / "demo").iterdir()}
        if not DEMO_FILES <= written:
            raise SystemExit(f"genie-inr demo did not write {sorted(DEMO_FILES - written)}")
        step(f"genie-inr {' '.join(demo)}: {len(written)} files", t0)

        output = start_and_stop_view(genie, work, env, args.timeout)
        ready = next(line for line in output.splitlines() if "editor ready" in line)
        step(f"genie-inr view bunny: {ready.split(':')[0].strip()}, then stopped by SIGINT", t0)
        print(f"wheel check passed in {time.perf_counter() - t0:.0f} s", flush=True)
        return 0
    finally:
        if args.keep:
            print(f"kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
            step(f"removed {tmp}", t0)


if __name__ == "__main__":
    sys.exit(main())
