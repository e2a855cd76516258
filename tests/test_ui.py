"""The MLflow UI end to end: real runs for the six estimators in a store, `mlflow ui`
started as `make ui` starts it (on a free loopback port), and Debian's headless
Chromium, driven by selenium, listing the runs and comparing them. Screenshots land in
reports/ui/."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import time
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

from guided_exploration import tracking
from guided_exploration.tracking import Nested, Tracked

ROOT = Path(__file__).resolve().parents[1]
SHOTS = ROOT / "reports" / "ui"
CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")
ESTIMATORS = ["uniform", "lex", "ba", "ba+lex", "oracle", "oracle_upper", "random"]
BUDGETS = [108, 212, 316]

pytestmark = pytest.mark.skipif(
    not (CHROMIUM and CHROMEDRIVER),
    reason="needs Debian's chromium and chromium-driver (.ci/run installs them: apt-get install chromium "
    "chromium-driver)",
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def store(tmp_path_factory, monkeypatch_module) -> tuple[str, str]:
    """A store holding a report run with one nested run per estimator x budget."""
    root = tmp_path_factory.mktemp("store")
    monkeypatch_module.chdir(root)
    metrics = {
        e: {str(b): {"kappa": round(0.05 * i + b / 2000, 4), "kappa_spread": 0.05} for b in BUDGETS}
        for i, e in enumerate(ESTIMATORS)
    }
    record = Tracked(
        "report",
        "ispy32",
        metrics=metrics,
        nested=Nested.grid(metrics, ("estimator", "budget"), "{estimator} @ {budget} s"),
    )
    run_id = tracking.log(record, {"estimator": {"names": ESTIMATORS}}, root=root)
    assert run_id
    return tracking.tracking_uri(root), run_id


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as patch:
        for name in ("DVC_ROOT", "DVC_EXP_NAME", "DVC_STAGE", "DVC_EXP_BASELINE_REV", tracking.SWITCH):
            patch.delenv(name, raising=False)
        yield patch


@pytest.fixture(scope="module")
def server(store):
    uri, _ = store
    port = free_port()
    command, env = tracking.ui_command(uri, port)
    log = open(Path(uri.removeprefix("sqlite:///")).with_name("server.log"), "w")  # noqa: SIM115
    process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    try:
        while True:
            if process.poll() is not None:
                raise AssertionError(
                    f"mlflow ui exited with {process.returncode}: {Path(log.name).read_text()[-2000:]}"
                )
            try:
                with urllib.request.urlopen(f"{url}/health", timeout=2) as response:
                    if response.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise AssertionError(f"mlflow ui did not answer in 120 s: {Path(log.name).read_text()[-2000:]}")
            time.sleep(0.5)
        yield url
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


def wait_for(driver, texts: list[str], timeout: float = 60) -> str:
    """The page's text once it shows every one of ``texts`` (a screenshot if it never does)."""
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        WebDriverWait(driver, timeout, poll_frequency=0.3).until(lambda d: all(t in page_text(d) for t in texts))
    except TimeoutException:
        SHOTS.mkdir(parents=True, exist_ok=True)
        driver.save_screenshot(str(SHOTS / "failure.png"))
        missing = [t for t in texts if t not in page_text(driver)]
        raise AssertionError(
            f"{driver.current_url} never showed {missing} (reports/ui/failure.png):\n{page_text(driver)[:1500]}"
        ) from None
    return page_text(driver)


def close_assistant(driver) -> None:
    """The assistant side panel hides half the table in a screenshot."""
    from selenium.webdriver.common.by import By

    for button in driver.find_elements(By.CSS_SELECTOR, "button[aria-label='Close']"):
        if button.is_displayed():
            button.click()


def experiment_id(url: str) -> str:
    query = urllib.parse.urlencode({"experiment_name": tracking.EXPERIMENT})
    with urllib.request.urlopen(f"{url}/ajax-api/2.0/mlflow/experiments/get-by-name?{query}", timeout=10) as response:
        return json.load(response)["experiment"]["experiment_id"]


def test_the_experiment_page_lists_the_estimators_runs(server, browser):
    from selenium.webdriver.common.by import By

    browser.get(f"{server}/{tracking.runs_page(experiment_id(server))}")
    wait_for(browser, ["report@ispy32"])
    # Nested runs are folded under their parent: unfold them with the button beside its name.
    for button in browser.find_elements(By.CSS_SELECTOR, '[col-id="attributes.`Run Name`"] button'):
        button.click()
    text = wait_for(browser, [f"{e} @ 108 s" for e in ESTIMATORS])
    for estimator in ESTIMATORS:
        assert f"{estimator} @ 212 s" in text or f"{estimator} @ 316 s" in text or f"{estimator} @ 108 s" in text
    close_assistant(browser)
    SHOTS.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(SHOTS / "mlflow_runs.png"))
    assert (SHOTS / "mlflow_runs.png").stat().st_size > 10_000


def test_the_compare_view_puts_the_estimators_side_by_side(server, browser, store):
    from mlflow import MlflowClient
    from selenium.webdriver.common.by import By

    uri, parent = store
    client = MlflowClient(tracking_uri=uri)
    children = client.search_runs(
        [experiment_id(server)], f"tags.`mlflow.parentRunId` = '{parent}' and params.budget = '108'"
    )
    assert sorted(r.data.params["estimator"] for r in children) == sorted(ESTIMATORS)
    ids = json.dumps([r.info.run_id for r in children])
    browser.get(
        f"{server}/#/compare-runs?runs={urllib.parse.quote(ids)}&experiments={urllib.parse.quote(json.dumps([experiment_id(server)]))}"
    )
    text = wait_for(browser, ["kappa", *(f"{e} @ 108 s" for e in ESTIMATORS)])
    assert "kappa_spread" in text and "estimator" in text
    close_assistant(browser)
    # Fold the plots away: the run names, params and metrics tables, one column per run, fill the screenshot.
    section = "//*[normalize-space(text())='{}']"
    browser.find_element(By.XPATH, section.format("Visualizations")).click()
    browser.execute_script(
        "arguments[0].scrollIntoView()", browser.find_element(By.XPATH, section.format("Run details"))
    )
    SHOTS.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(SHOTS / "mlflow_compare.png"))
