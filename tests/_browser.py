"""Render a page in headless Chromium (selenium) and read its tables back as the browser
laid them out. In CI (``CI=true``) a missing browser fails the test; locally it skips."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

CHROMIUM = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")
DRIVER = ("/usr/bin/chromedriver",)
#: The explorer page's Stop, timed in the browser (for ``execute_async_script``): clicks
#: the "stop" button and returns the seconds until the "status" text reads "stopped".
#: Shared by tests/test_explore_browser.py and benchmarks/explorer.py.
STOP_AND_TIME = """const done = arguments[arguments.length - 1];
    const doc = Bokeh.documents[0];
    const status = Bokeh.index.find_one(doc.get_model_by_name("status"));
    const t0 = performance.now();
    Bokeh.index.find_one(doc.get_model_by_name("stop")).button_el.click();
    const poll = setInterval(() => {
      if (status.markup_el.textContent.startsWith("stopped")) {
        clearInterval(poll); done((performance.now() - t0) / 1000);
      }
    }, 5);"""


def _first(paths: tuple[str, ...], name: str) -> str | None:
    found = [p for p in paths if os.path.exists(p)]
    return found[0] if found else shutil.which(name)


def _unavailable(why: str) -> None:
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"headless Chromium is required in CI: {why}")
    pytest.skip(why)


def browser_tables(page: Path) -> tuple[list[list[list[str]]], str]:
    """The tables of ``page`` as rows of cell texts (header rows included), and the page's
    visible text."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.by import By
    except ImportError:
        _unavailable("selenium is not installed (pip install '.[test]')")
    binary = _first(CHROMIUM, "chromium")
    driver_path = _first(DRIVER, "chromedriver")
    if binary is None or driver_path is None:
        _unavailable("chromium or chromedriver is not installed")
    opts = webdriver.ChromeOptions()
    opts.binary_location = binary
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        opts.add_argument(arg)
    driver = webdriver.Chrome(service=Service(driver_path), options=opts)
    try:
        driver.get(page.resolve().as_uri())
        tables = [[[c.text.strip() for c in row.find_elements(By.CSS_SELECTOR, "th, td")]
                   for row in table.find_elements(By.TAG_NAME, "tr")]
                  for table in driver.find_elements(By.TAG_NAME, "table")]
        text = driver.find_element(By.TAG_NAME, "body").text
    finally:
        driver.quit()
    return tables, text


def check_report_page(page: Path) -> None:
    """Every row of the statements table has its five cells, the verdict in the fourth;
    no Markdown markup shows as literal characters."""
    tables, text = browser_tables(page)
    statements = [t for t in tables if t and t[0][:1] == ["statement"]]
    assert statements, "no statements table in the rendered page"
    rows = statements[0]
    assert rows[0] == ["statement", "paper", "computed", "verdict", "note"]
    for row in rows[1:]:
        assert len(row) == 5, row
        assert row[3] in ("agrees", "differs"), row
    assert "**" not in text
