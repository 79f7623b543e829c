"""A headless-browser screenshot of the Snakemake report opened on one sweep's table, for the
docs (docs/images/report_sweep_table.png). A developer's tool: not part of the test suite.

    python tools/report_screenshot.py                        # runs .test's config, reports it
    python tools/report_screenshot.py --report report.html   # an existing report

The report is one page whose results are shown by clicking; a copy of it gets a script at its
end that opens the table (the report's own ``app.setView``, as its Sweeps menu does), and
headless Chromium photographs that copy. The picture is trimmed to what the page drew and
reduced to a palette of 128 colours (a table is a few flat colours: the file drops to about a
fifth).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
#: Milliseconds of page time Chromium lets pass before the picture: the report's scripts
#: render their React app, then the opened table's frame.
SETTLE_MS = 4000
OPEN_TABLE = """
<script>
window.addEventListener("load", () => setTimeout(() => {{
    const path = Object.keys(results).find(p => p.endsWith("tables/{sweep}.html"));
    app.setView({{navbarMode: "subcategory", category: "Sweeps", subcategory: {sweep_json},
                  content: "html", contentPath: results[path].data_uri, resultPath: path}});
}}, 200));
</script>
"""


def build_report(workdir: Path, cores: int) -> Path:
    """Run the workflow on ``workdir``'s config and write its report there."""
    snakemake = [str(BIN / "snakemake"), "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
                 f"-c{cores}"]
    subprocess.run(snakemake, check=True, cwd=ROOT)
    report = workdir / "report.html"
    subprocess.run([*snakemake, "--report", str(report)], check=True, cwd=ROOT)
    return report


def opened_on_table(report: Path, sweep: str, target: Path) -> Path:
    """A copy of ``report`` that opens on ``sweep``'s table page."""
    html = report.read_text(encoding="utf-8")
    script = OPEN_TABLE.format(sweep=sweep, sweep_json=json.dumps(sweep))
    end = html.rindex("</body>")  # the page's own: the scripts hold the string too
    target.write_text(html[:end] + script + html[end:], encoding="utf-8")
    return target


def screenshot(page: Path, png: Path, width_px: int, height_px: int) -> Path:
    """Headless Chromium's picture of ``page``, the window ``width_px`` x ``height_px``."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("no chromium on PATH (apt-get install chromium)")
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu",
                        "--hide-scrollbars", f"--user-data-dir={profile}",
                        f"--virtual-time-budget={SETTLE_MS}",
                        f"--window-size={width_px},{height_px}", f"--screenshot={png}",
                        page.as_uri()], check=True, capture_output=True)
    return png


def shrink(png: Path, colours: int = 128) -> int:
    """Trim the white below what the page drew (headless Chromium's window is taller than
    its page) and reduce ``png`` to a palette of ``colours``; its size in bytes after."""
    from PIL import Image, ImageChops

    with Image.open(png) as image:
        rgb = image.convert("RGB")
    drawn = ImageChops.difference(rgb, Image.new("RGB", rgb.size, "white")).getbbox()
    if drawn is not None:
        rgb = rgb.crop((0, 0, rgb.width, min(rgb.height, drawn[3] + 8)))
    rgb.quantize(colours).save(png, optimize=True)
    return png.stat().st_size


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", type=Path,
                        help="an existing report.html (default: run --workdir and report it)")
    parser.add_argument("--workdir", type=Path, default=ROOT / ".test",
                        help="the workflow folder to run (default: .test, its tiny config)")
    parser.add_argument("--sweep", default="n_x_mu0", help="whose table (default: n_x_mu0)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs/images/report_sweep_table.png")
    parser.add_argument("--size", default="1400x480", help="window WIDTHxHEIGHT [px]")
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args(argv)
    report = args.report or build_report(args.workdir.resolve(), args.cores)
    width_px, height_px = (int(v) for v in args.size.split("x"))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        page = opened_on_table(report, args.sweep, Path(tmp) / "report.html")
        screenshot(page, args.out.resolve(), width_px, height_px)
    print(f"{args.out}: {shrink(args.out) / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
