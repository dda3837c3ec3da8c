"""How long the HTML report of ``bhadyn study all`` takes to draw in headless Chromium.

Builds the report of a ``study all`` folder (``--folder``; default: the docs' full-length
cases in ``docs/studies/li2020-model`` where their result files are present, else a short
``study all`` run in a temporary folder), opens it in Debian's Chromium through Playwright
(``$BHADYN_CHROMIUM`` or ``chromium`` on the PATH; nothing is downloaded) and prints the page's
size and the seconds from navigation until every figure is drawn, best of ``--repeat``.

    python benchmarks/bench_report.py --repeat 3
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

DOCS_ALL = Path(__file__).resolve().parents[1] / "docs" / "studies" / "li2020-model"


def _folder(given: str | None, scratch: Path) -> Path:
    if given:
        return Path(given)
    cases = list(DOCS_ALL.glob("*/cases/*"))
    if len(cases) >= 13 and all((c / "result.nc").is_file() for c in cases):
        return DOCS_ALL
    from bhadyn.studies import load_study, run_studies

    out = scratch / "study-all"
    run_studies(load_study("all"), out, short=True, workers=2)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", help="a `bhadyn study all` folder")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    from bhadyn.studies import build_report

    chromium = os.environ.get("BHADYN_CHROMIUM") or shutil.which("chromium")
    if not chromium:
        raise SystemExit("no Chromium: apt-get install chromium, or set $BHADYN_CHROMIUM")
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        folder = _folder(args.folder, scratch)
        page_file = scratch / "all.html"
        page_file.write_text(build_report(folder), encoding="utf-8")
        size = page_file.stat().st_size
        times = []
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            for _ in range(args.repeat):
                page = browser.new_page(viewport={"width": 1400, "height": 900})
                start = time.perf_counter()
                page.goto(page_file.resolve().as_uri())
                page.wait_for_selector("body[data-rendered=true]", state="attached",
                                       timeout=120_000)
                times.append(time.perf_counter() - start)
                page.close()
            browser.close()
    print(f"report of {folder}: {size / 1e6:.1f} MB")
    print(f"drawn in {min(times):.2f} s (best of {len(times)}; all: "
          + ", ".join(f"{t:.2f}" for t in times) + ")")


if __name__ == "__main__":
    main()
