"""``leaderboard/index.html`` in headless Chromium: loads from a file URL with nothing from a network and no
script; one section per scenario, main track first, then the paper track, then the frozen v0 random
scenarios; a chart per section with the held-out success of each ranked entry, its CI whisker and the main
track's reference lines; rows that open to the entry's figures and reproduce commands; no horizontal
overflow at 1280 px nor on a phone (390 px) (SPEC §9).

Needs the Debian packages ``chromium`` and ``chromium-driver`` and the ``selenium`` package; skipped, with
the reason, when any is missing. The network is cut twice: the page's Content-Security-Policy, and a
browser whose proxy and host resolver lead nowhere.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
from leaderboard_helpers import RANKING_CASE, make_ranking_case, reproduces, tiny_png, write_file

from auvbench import scenarios
from auvbench.leaderboard.build import PAGE, plan, write_outputs
from auvbench.leaderboard.validate import Registered
from auvbench.scenarios.protocol import canonical_protocol

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
SCREENSHOT_DIR = os.environ.get("AUVBENCH_SCREENSHOT_DIR")
"""Set it to keep the page's screenshots (the test always takes them, to a temporary folder otherwise)."""
WIDTHS = (1280, 390)  # a laptop screen and a phone

REGISTRY = {
    "SingleObstacle": Registered(0, randomised=False),
    "RandomStatic": Registered(3, randomised=True, versions=(0, 1, 2, 3)),
}
MEASURED = {"blind_route": {"name": "bend 0.5 -10 m", "test_success": 0.029}, "controller": 0.999, "n_test_seeds": 1000}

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
        "--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars",
        f"--user-data-dir={tmp_path / 'chromium-profile'}",
    ):  # fmt: skip
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def on_random_static(root: Path, version: int, rates: list[float], clearance: float, **env_kwargs: str):
    """Edit a submission onto RandomStatic-v<version> (its canonical protocol; from v1 on, Monitor logs that record
    each training layout seed) with these per-run test-seed success rates."""

    def edit(data):
        result = data["result"]
        result["scenario"].update(
            id=f"auvbench/RandomStatic-v{version}", name="RandomStatic", version=version, randomised=True
        )
        seeds = list(canonical_protocol(True, version).seeds)
        result["evaluation"].update(seeds=seeds, episodes_per_agent=len(seeds), env_kwargs=env_kwargs)
        result["metrics"].update(mean_min_distance=None, mean_min_clearance=clearance, success_count=0)
        for agent, rate in zip(result["per_agent"], rates, strict=True):
            agent["final_success"] = rate
        if version >= 1:
            env = f"auvbench/RandomStatic-v{version}"
            header = f'#{{"t_start": 0.0, "env_id": "{env}"}}\nr,l,t,is_success,layout_seed\n'
            for log in result["logs"]:
                log.update(write_file(root, log["path"], (header + "-1.0,10,0.0,False,3\n").encode()))
            data["protocol"] = {"name": "budget", "episodes": None, "timesteps": 1000}

    return edit


def page_of(repo: Path, make_submission) -> Path:
    """A repository with entries on three tracks, the main track's reference lines for RandomStatic-v3
    and its held-out curves figure; the page built."""
    (repo / "docs").mkdir()
    (repo / "docs" / "scenario_properties.json").write_text(json.dumps({"RandomStatic-v3": MEASURED}))
    write_file(repo, "docs/figures/reproduction/RandomStatic-v3/test_success_curves.png", tiny_png(9))
    make_ranking_case(make_submission)
    make_submission("Oracle", edit=lambda d: d["result"]["evaluation"]["env_kwargs"].update(observation="oracle"))
    make_submission("Sighted", edit=on_random_static(repo, 3, [0.9, 0.7, 0.8], 2.0))
    make_submission("Blind", edit=on_random_static(repo, 3, [0.02, 0.03, 0.05], 1.0, observation="blind"))
    make_submission("Old", edit=on_random_static(repo, 0, [0.5, 0.4, 0.6], 3.0))
    write_outputs(repo, plan(repo, REGISTRY, reproduces).outputs)
    return repo / PAGE


def sections(driver) -> list[tuple[str, str]]:
    found = driver.execute_script(
        "return Array.from(document.querySelectorAll('section.scenario'))"
        ".map(s => [s.dataset.track, s.dataset.scenario]);"
    )
    return [tuple(pair) for pair in found]


def section_facts(driver, scenario: str) -> dict:
    return driver.execute_script(
        """
        const s = document.querySelector(`section.scenario[data-scenario="${arguments[0]}"]`);
        const chart = s.querySelectorAll('svg.chart');
        const ref = kind => Array.from(s.querySelectorAll(`svg.chart g.ref.${kind}`)).map(g => Number(g.dataset.rate));
        return {
            charts: chart.length,
            blind: ref('blind'), privileged: ref('privileged'),
            points: Array.from(s.querySelectorAll('svg.chart g.point')).map(
                g => [g.dataset.method, Number(g.dataset.value), g.querySelectorAll('line.ci').length > 0]),
            rows: Array.from(s.querySelectorAll('details.entry')).map(
                d => [d.querySelector('summary .method').firstChild.textContent, d.dataset.task]),
            empty: s.querySelector('p.empty') ? s.querySelector('p.empty').textContent : null,
        };
        """,
        scenario,
    )


def viewport(driver, width: int, height: int = 900) -> None:
    driver.execute_cdp_cmd(
        "Emulation.setDeviceMetricsOverride",
        {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
    )


def overflow(driver, width: int) -> tuple[int, int]:
    """(scrollWidth, innerWidth) of the page in a viewport ``width`` px wide."""
    viewport(driver, width)
    return tuple(driver.execute_script("return [document.documentElement.scrollWidth, window.innerWidth];"))


def screenshot(driver, width: int, path: Path) -> None:
    """The whole page (up to 12,000 px tall) at ``width``, to be looked at."""
    viewport(driver, width, min(driver.execute_script("return document.documentElement.scrollHeight;"), 12_000))
    assert driver.save_screenshot(str(path))


def test_page_has_a_section_and_chart_per_scenario_rows_that_open_and_no_overflow(repo, make_submission, browser):
    from selenium.webdriver.support.ui import WebDriverWait

    page = page_of(repo, make_submission)
    browser.get(page.as_uri())

    # One section per scenario, main track first (every registered v3 scenario, entries or not), then the paper
    # track, then the frozen v0 random scenarios.
    main = [scenarios.get(name).gym_id for name in scenarios.names() if scenarios.get(name).track == "main"]
    assert sections(browser) == (
        [("main", scenario) for scenario in main]
        + [("paper", "auvbench/SingleObstacle-v0"), ("v0-random", "auvbench/RandomStatic-v0")]
    )

    # Main track with entries: the chart's points with whiskers (sighted and blind twin), its reference lines.
    static = section_facts(browser, "auvbench/RandomStatic-v3")
    assert static["charts"] == 1 and static["blind"] == [0.029] and static["privileged"] == [0.999]
    assert static["points"] == [["Sighted", 0.8, True], ["Blind", pytest.approx(0.033333), True]]
    assert static["rows"] == [
        ["Sighted", "auvbench/RandomStatic-v3"],
        ["Blind", "auvbench/RandomStatic-v3 observation=blind"],
    ]
    # Main track before its first entry: the section, its chart, no reference lines where none are measured.
    dynamic = section_facts(browser, "auvbench/RandomDynamic-v3")
    assert dynamic["charts"] == 1 and dynamic["points"] == [] and dynamic["rows"] == []
    assert dynamic["blind"] == dynamic["privileged"] == [] and dynamic["empty"].startswith("No entries yet")
    # Paper track: every ranked entry on the chart, in rank order, the env-kwargs task after; no reference lines.
    paper = section_facts(browser, "auvbench/SingleObstacle-v0")
    ranked = ["Bravo", "Charlie", "Delta", "Alpha", "Echo", "Foxtrot"]
    assert [name for name, *_ in paper["points"]] == [*ranked, "Oracle"]
    assert [name for name, _ in paper["rows"]] == [*ranked, "Oracle"]
    assert paper["charts"] == 1 and paper["blind"] == paper["privileged"] == []
    assert {name for name, *_ in RANKING_CASE} == set(ranked)
    old = section_facts(browser, "auvbench/RandomStatic-v0")
    assert old["points"] == [["Old", 0.5, True]] and old["blind"] == []

    # Nothing runs and nothing comes from a network; every row opens to its figures and commands.
    assert browser.execute_script("return document.scripts.length;") == 0
    bravo = browser.find_element("css selector", "#entry-bravo")
    assert bravo.get_attribute("open") is None
    bravo.find_element("css selector", "summary").click()
    assert bravo.get_attribute("open") == "true"
    commands = [element.text for element in bravo.find_elements("css selector", "pre")]
    assert commands[0] == "python -m auvbench.leaderboard verify leaderboard/submissions/bravo.json"
    assert commands[1].startswith("python -m auvbench.evaluate --scenario auvbench/SingleObstacle-v0 \\")
    assert "leaderboard/submissions/bravo/seed2/agent.zip" in commands[1]
    sighted = browser.find_element("css selector", "#entry-sighted")
    figures = [a.get_attribute("href") for a in sighted.find_elements("css selector", ".figs a")]
    assert [url.rsplit("/", 1)[1] for url in figures] == ["learning_curve.png", "test_success_curves.png"]
    assert not bravo.find_elements("css selector", "a[href$='test_success_curves.png']")  # only where it exists
    browser.execute_script("document.querySelectorAll('details.entry').forEach(d => d.open = true);")
    # thumbnails load lazily, as a row opens on screen: load them all now
    browser.execute_script("document.querySelectorAll('details.entry img').forEach(i => i.loading = 'eager');")
    WebDriverWait(browser, 10).until(
        lambda driver: driver.execute_script(
            "return Array.from(document.querySelectorAll('details.entry img')).every(i => i.complete);"
        )
    )
    loaded = browser.execute_script(
        "return Array.from(document.querySelectorAll('details.entry img')).map(i => i.naturalWidth === 24);"
    )
    assert loaded == [True] * 12  # 10 entry figures and the held-out curves twice, found relative to leaderboard/
    sources = browser.execute_script(
        "return Array.from(document.querySelectorAll('[src], link[href]')).map(e => e.src || e.href);"
    )
    assert len(sources) == 12 and all(url.startswith("file://") for url in sources)

    # No horizontal scrolling at 1280 px nor on a phone, rows open or closed; a screenshot of each.
    shots = Path(SCREENSHOT_DIR) if SCREENSHOT_DIR else page.parent
    shots.mkdir(parents=True, exist_ok=True)
    for width in WIDTHS:
        assert overflow(browser, width) == (width, width)
        screenshot(browser, width, shots / f"leaderboard-page-{width}-open.png")
    browser.execute_script("document.querySelectorAll('details.entry').forEach(d => d.open = false);")
    for width in WIDTHS:
        assert overflow(browser, width) == (width, width)
        screenshot(browser, width, shots / f"leaderboard-page-{width}.png")
