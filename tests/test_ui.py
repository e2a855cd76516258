"""The MLflow UI end to end, on a store the pipeline fills itself: the real `track` stage
(stages/track.py) on the committed reports (every protocol's metrics.json and exp2's
adaptive.json) in a scratch copy, then `guided-exploration ui` (what `make ui` runs, on a
free loopback port) and Debian's headless Chromium, driven by selenium, on the pages it
prints: the list of experiments (one per protocol) and exp2's chart view of the paper's
estimators as the track stage saved it (kappa against the budget, one line per estimator). The screenshots are test
artifacts under the pytest tmp dir (their paths printed)."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
import yaml

from guided_exploration import tracking

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")
PARAMS = yaml.safe_load((ROOT / "params.yaml").read_text())
PROTOCOLS = list(PARAMS["protocol"])
PAPER = PARAMS["estimator"]["names"]
EXP2 = json.loads((ROOT / "reports" / "exp2" / "metrics.json").read_text())
ENV = ("DVC_ROOT", "DVC_EXP_NAME", "DVC_STAGE", "DVC_EXP_BASELINE_REV", "MLFLOW_TRACKING_URI", tracking.SWITCH)

pytestmark = pytest.mark.skipif(
    not (CHROMIUM and CHROMEDRIVER),
    reason="needs Debian's chromium and chromium-driver (.ci/run installs them: apt-get install chromium "
    "chromium-driver)",
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def environment() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ENV}
    return env | {"PATH": f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"}


@pytest.fixture(scope="module")
def shots(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("screenshots")
    print(f"\nscreenshots in {folder}")
    return folder


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    """A scratch copy of the repository's params.yaml and committed reports, tracked by
    the real `track` stage: its folder (mlflow.db, mlruns/)."""
    root = tmp_path_factory.mktemp("repo")
    shutil.copy(ROOT / "params.yaml", root / "params.yaml")
    (root / "dvc.yaml").write_text("stages: {}\n")
    shutil.copytree(ROOT / "reports", root / "reports")
    result = subprocess.run(
        [sys.executable, str(ROOT / "stages" / "track.py")],
        cwd=root,
        env=environment(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "stage runs: 0 logged, 0 present, 0 not tracked" in result.stdout, result.stdout  # no stage ran here
    assert f"results runs: {len(PROTOCOLS) + len(PARAMS.get('beyond') or {})} logged" in result.stdout, result.stdout
    return root


@pytest.fixture(scope="module")
def server(store) -> dict[str, str]:
    """`guided-exploration ui` in the store's folder: the URLs it prints, by what they show."""
    port = free_port()
    log_path = store / "ui.log"
    log = open(log_path, "w")  # noqa: SIM115
    process = subprocess.Popen(
        [sys.executable, "-m", "guided_exploration.cli", "ui", "--port", str(port)],
        cwd=store,
        env=environment(),
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    try:
        while True:
            if process.poll() is not None:
                raise AssertionError(f"the ui command exited with {process.returncode}: {log_path.read_text()[-2000:]}")
            try:
                with urllib.request.urlopen(f"{base}/health", timeout=2) as response:
                    if response.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise AssertionError(f"mlflow ui did not answer in 120 s: {log_path.read_text()[-2000:]}")
            time.sleep(0.5)
        printed = log_path.read_text()
        urls = re.findall(rf"{re.escape(base)}/\S*", printed)
        assert len(urls) == 2, printed
        yield {"chart": urls[0], "experiments": urls[1], "printed": printed}
    finally:
        os.killpg(process.pid, signal.SIGTERM)  # the server and its uvicorn worker, started in their own group
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
        log.close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    options.binary_location = CHROMIUM
    profile = tmp_path_factory.mktemp("chromium")
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        f"--user-data-dir={profile}",
        "--window-size=1600,1200",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def page_text(driver) -> str:
    return driver.execute_script("return document.body ? document.body.innerText : ''")


def wait_until(driver, check, what: str, shots: Path, timeout: float = 60):
    """``check(driver)``'s first truthy value (a screenshot if it never comes)."""
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.3).until(check)
    except TimeoutException:
        driver.save_screenshot(str(shots / "failure.png"))
        raise AssertionError(
            f"{driver.current_url} never showed {what} ({shots / 'failure.png'}):\n{page_text(driver)[:1500]}"
        ) from None


def wait_for(driver, texts: list[str], shots: Path, timeout: float = 60) -> str:
    wait_until(driver, lambda d: all(t in page_text(d) for t in texts), str(texts), shots, timeout)
    return page_text(driver)


def close_assistant(driver) -> None:
    """The assistant side panel hides half the page in a screenshot."""
    from selenium.webdriver.common.by import By

    for button in driver.find_elements(By.CSS_SELECTOR, "button[aria-label='Close']"):
        if button.is_displayed():
            button.click()


def test_the_ui_command_prints_the_exp2_chart_view_and_the_experiments(server):
    assert "compareRunsMode=CHART" in server["chart"] and f"viewStateShareKey={tracking.VIEW}" in server["chart"]
    assert server["experiments"].endswith(tracking.EXPERIMENTS_PAGE)


def test_the_first_screen_lists_every_protocol(server, browser, shots):
    browser.get(server["experiments"])
    names = [tracking.results_experiment(p) for p in PROTOCOLS]
    wait_for(browser, [*names, tracking.results_experiment("exp2.adaptive")], shots)  # on its first page
    close_assistant(browser)
    assert browser.save_screenshot(str(shots / "mlflow_experiments.png"))
    assert (shots / "mlflow_experiments.png").stat().st_size > 10_000


# The chart cards of a metric, by their title, with the x values of each line of its plot.
CHART_LINES = """
const title = arguments[0];
for (const plot of document.querySelectorAll('.js-plotly-plot')) {
  let card = plot;
  for (let i = 0; i < 12 && card; i++) {
    card = card.parentElement;
    const head = card && card.innerText.split('\\n')[0].trim();
    if (head === title) {
      return (plot.data || []).map(t => ({name: t.name, x: t.x, y: t.y}));
    }
  }
}
return null;
"""


def test_the_exp2_chart_view_draws_kappa_against_the_budget_one_line_per_estimator(server, browser, shots):
    from selenium.webdriver.common.by import By

    browser.get(server["chart"])
    # The view the track stage saved: the paper's estimators only, every run drawn, the kappa charts first.
    wait_for(browser, [f"{len(PAPER)} matching runs", *PAPER], shots)
    close_assistant(browser)
    search = wait_until(
        browser,
        lambda d: next(iter(d.find_elements(By.CSS_SELECTOR, "input[placeholder='Search metric charts']")), None),
        "the metric charts' search box",
        shots,
    )
    assert search.get_attribute("value") == "kappa"
    lines = wait_until(
        browser,
        lambda d: (found := d.execute_script(CHART_LINES, "kappa")) and len(found) >= len(PAPER) and found,
        "a kappa chart with a line per estimator",
        shots,
    )
    # MLflow draws each run's line as two traces (the line, its points) with the same data.
    by_run = {line["name"]: line for line in lines}
    assert sorted(by_run) == sorted(PAPER)  # one line per estimator, nothing else
    assert all(line["x"] == by_run[line["name"]]["x"] for line in lines)
    budgets = sorted(int(b) for b in EXP2["ba"])
    for line in by_run.values():
        assert line["x"] == budgets  # the budgets (seconds) on the axis
        assert line["y"] == pytest.approx([EXP2[line["name"]][str(b)]["kappa"] for b in budgets], abs=1e-6)
    assert f"{PAPER[0]} (kappa)" in page_text(browser)  # the legend
    time.sleep(1)  # the plots' transition
    assert browser.save_screenshot(str(shots / "mlflow_exp2_kappa.png"))
    assert (shots / "mlflow_exp2_kappa.png").stat().st_size > 10_000
