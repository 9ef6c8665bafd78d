"""The web app in a real headless browser (Debian's chromium driven by Playwright)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from .svc import Server, ServiceWorld, upload, wait_done

CHROMIUM = Path(os.environ.get("RETAILMAP_CHROMIUM", "/usr/bin/chromium"))
#: The flags a root, offline sandbox needs (no background networking: this machine refuses it).
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
]


@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} not found: `make browser` installs Debian's chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=FLAGS, headless=True)
        yield b
        b.close()


def test_upload_watch_and_explore_the_store(browser, server: Server, service_world: ServiceWorld, tmp_path):
    """Upload a run, watch its page reach done, open the store, hover a department, click it, find a product."""
    robot = server.client(service_world.tokens["robot"])
    run_id = upload(robot, "model", service_world.bundle_tar).json()["run_id"]
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.goto(server.url + "/stores/model")
    assert page.url.endswith("/login")  # no cookie yet: the store page sends us to log in
    page.fill("#token", service_world.tokens["viewer"])
    page.click("button[type=submit]")
    page.wait_for_url(server.url + "/")
    page.goto(f"{server.url}/runs/{run_id}")
    page.wait_for_function("document.getElementById('status').textContent === 'done'", timeout=240_000)
    assert "department_map.png" in page.inner_text("#files")
    page.screenshot(path=str(tmp_path / "run.png"))
    assert wait_done(robot, run_id)["status"] == "done"

    page.goto(server.url + "/")
    page.click("text=model")
    page.wait_for_selector("#deptmap svg polygon.span")
    span = page.locator("#deptmap svg polygon.span").first
    dept = span.get_attribute("data-name")
    span.hover()
    assert dept in page.inner_text("#hover") and " m (side " in page.inner_text("#hover")
    span.click()
    assert page.locator("#productlist li").count() >= 1
    legend = page.inner_text("table.legend")
    assert dept in legend and "not filmed" in legend
    page.screenshot(path=str(tmp_path / "store.png"), full_page=True)

    name = page.locator("#productlist li").first.inner_text().split(" at ")[0]
    page.fill("#q", name[: max(4, len(name) - 2)].lower())  # partial, lower case
    page.click("#finder button")
    page.wait_for_selector("#found li")
    assert name.split()[0].lower() in page.inner_text("#found").lower()
    page.screenshot(path=str(tmp_path / "find.png"), full_page=True)
    page.close()


def test_store_page_is_usable_on_a_tablet(browser, server: Server, service_world: ServiceWorld):
    """At a portrait tablet width the map and the side panels stack and nothing overflows sideways."""
    page = browser.new_page(viewport={"width": 768, "height": 1024})
    page.goto(server.url + "/login")
    page.fill("#token", service_world.tokens["viewer"])
    page.click("button[type=submit]")
    page.goto(server.url + "/stores/model")
    width = page.evaluate("document.documentElement.scrollWidth")
    assert width <= 768
    page.close()
