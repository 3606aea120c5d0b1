"""``leaderboard/index.html`` in headless Chromium: loads from a file URL with no network, shows every entry,
sorts by a clicked column, filters by task (SPEC §9).

Needs the Debian packages ``chromium`` and ``chromium-driver`` and the ``selenium`` package; skipped, with
the reason, when any is missing. The network is cut twice: the page's Content-Security-Policy, and a
browser whose proxy and host resolver lead nowhere.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from leaderboard_helpers import RANKING_CASE, make_ranking_case, reproduces

from auvbench.leaderboard.build import PAGE, plan, write_outputs
from auvbench.leaderboard.validate import Registered

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
SCREENSHOT_DIR = os.environ.get("AUVBENCH_SCREENSHOT_DIR")
"""Set it to keep the page's screenshot (the test always takes one, to a temporary folder otherwise)."""

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None or CHROMEDRIVER is None,
        reason="headless Chromium test needs the Debian packages chromium and chromium-driver "
        "(apt-get install -y chromium chromium-driver)",
    ),
]


@pytest.fixture
def browser(tmp_path):
    webdriver = pytest.importorskip("selenium.webdriver", reason="needs selenium (pip install selenium)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-extensions",
        "--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND", "--window-size=1600,900",
        f"--user-data-dir={tmp_path / 'chromium-profile'}",
    ):  # fmt: skip
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def method_order(driver) -> list[str]:
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('#leaderboard tbody tr'))"
        ".filter(r => !r.hidden).map(r => r.cells[1].querySelector('span').textContent);"
    )


def test_page_shows_sorts_and_filters_offline(repo, make_submission, browser, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    make_ranking_case(make_submission)
    make_submission("Oracle", edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(observation="oracle"))
    registry = {"SingleObstacle": Registered(0, randomised=False)}
    write_outputs(repo, plan(repo, registry, reproduces).outputs)

    browser.get((repo / PAGE).as_uri())
    names = [name for name, *_ in RANKING_CASE]
    assert method_order(browser) == ["Bravo", "Charlie", "Delta", "Alpha", "Echo", "Foxtrot", "Oracle"]
    assert browser.find_element(By.ID, "shown-count").text == "7"

    sources = browser.execute_script(
        "return Array.from(document.querySelectorAll('[src], link[href]')).map(e => e.src || e.href);"
    )
    assert len(sources) == 7 and all(url.startswith("file://") for url in sources)  # nothing from a network
    loaded = browser.execute_script("return Array.from(document.images).map(i => i.complete && i.naturalWidth === 24);")
    assert loaded == [True] * 7  # every entry's figure, found by its path relative to leaderboard/

    headers = {th.get_attribute("data-key"): th for th in browser.find_elements(By.CSS_SELECTOR, "thead th")}
    headers["method"].click()
    assert method_order(browser) == sorted([*names, "Oracle"], key=str.lower)
    assert headers["method"].get_attribute("aria-sort") == "ascending"
    # Steps: Delta 1000, Oracle 2000, Alpha and Echo 3000 (ties keep the leaderboard's order), Charlie
    # 5000, Bravo 9000, Foxtrot never converged (null: last in both directions).
    headers["steps"].click()
    assert method_order(browser) == ["Delta", "Oracle", "Alpha", "Echo", "Charlie", "Bravo", "Foxtrot"]
    headers["steps"].click()
    assert method_order(browser) == ["Bravo", "Charlie", "Alpha", "Echo", "Oracle", "Delta", "Foxtrot"]
    assert headers["steps"].get_attribute("aria-sort") == "descending"

    Select(browser.find_element(By.ID, "scenario-filter")).select_by_value(
        "auvbench/SingleObstacle-v0 observation=oracle"
    )
    assert method_order(browser) == ["Oracle"]
    assert browser.find_element(By.ID, "shown-count").text == "1"
    Select(browser.find_element(By.ID, "scenario-filter")).select_by_value("")
    headers["rank"].click()
    assert len(method_order(browser)) == 7

    shots = Path(SCREENSHOT_DIR) if SCREENSHOT_DIR else tmp_path
    shots.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(shots / "leaderboard-page.png"))
