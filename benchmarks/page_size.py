"""The panda's self-contained playback page: its size, packed and unpacked, and the picture.

Runs the ``panda`` scenario, records its scene once, and writes it twice: packed (what
``supertwist view --html`` writes: meshes stored once, gzip-compressed) and unpacked (each command
one base64 string, as earlier releases wrote it). Both are opened in headless Chromium paused at
t = 1 s at the default camera; the screenshots are compared pixel by pixel outside the packed
page's own overlays (legend, time bar). Prints the sizes and the count of differing pixels.

    .venv/bin/python benchmarks/page_size.py [--out DIR]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
from pathlib import Path

import meshcat
import numpy as np
from matplotlib.image import imread
from meshcat.servers.zmqserver import VIEWER_ROOT

from supertwist.run import run_scenario
from supertwist.viz import page as vpage
from supertwist.viz import scene as vscene
from supertwist.viz.static import RecordingWindow

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update",
         "--disable-sync"]  # fmt: skip
OVERLAYS = [(slice(0, 110), slice(0, 260)), (slice(700, 768), slice(0, 1024)),
            (slice(0, 24), slice(760, 1024))]  # fmt: skip


def shot(page: Path, png: Path) -> np.ndarray:
    exe = shutil.which("chromium") or "chromium"
    with tempfile.TemporaryDirectory() as prof:
        cmd = [
            exe,
            *FLAGS,
            f"--user-data-dir={prof}",
            f"--screenshot={png}",
            "--window-size=1024,768",
            "--virtual-time-budget=8000",
            page.resolve().as_uri(),
        ]
        subprocess.run(cmd, capture_output=True, timeout=120, check=True)  # fmt: skip
    img = imread(png)[..., :3].astype(float)
    for rows, cols in OVERLAYS:
        img[rows, cols] = 0.0
    return img


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(tempfile.mkdtemp(prefix="st-page-")))
    args = ap.parse_args()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    run = run_scenario("panda", out / "run", progress=False, figures=False)
    result = run.result
    robot = result.load_robot()
    w = RecordingWindow()
    vscene.build_result_scene(meshcat.Visualizer(window=w), robot, result, play=False)
    script = ("viewer.animator.play(); viewer.animator.seek(1.0); viewer.animator.pause();"
              "viewer.animator.display_progress(1.0);")  # fmt: skip
    packed, unpacked = out / "packed.html", out / "unpacked.html"
    packed.write_text(w.html(script, title="panda"))
    js = (Path(VIEWER_ROOT) / "main.min.js").read_text()
    unpacked.write_text(vpage.unpacked_page_html(js, w.commands(), script))
    a, b = shot(unpacked, out / "unpacked.png"), shot(packed, out / "packed.png")
    diff = np.abs(a - b).max(axis=2) > 0.05
    print(f"unpacked page: {unpacked.stat().st_size / 1e6:.1f} MB ({unpacked})")
    print(f"packed page:   {packed.stat().st_size / 1e6:.1f} MB ({packed})")
    print(f"pixels that differ (outside the overlays): {int(diff.sum())} of {diff.size}")
    print(f"screenshots: {out / 'unpacked.png'}, {out / 'packed.png'}")


if __name__ == "__main__":
    main()
