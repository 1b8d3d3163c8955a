"""A headless Chromium for the report tests (Debian's chromium and chromedriver through Selenium), and tiny gain
predictors for the explorer benchmarks."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"


@pytest.fixture
def chromium_driver():
    """Headless Debian chromium through Selenium; skipped only where it is missing and SYMNAV_REQUIRE_BROWSER unset."""
    required = bool(os.environ.get("SYMNAV_REQUIRE_BROWSER"))
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not Path(p).exists()]
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        missing.append("the selenium package (pip install -e '.[dev]')")
    if missing:
        reason = (
            f"no headless browser: {', '.join(missing)} missing "
            "(apt-get install chromium chromium-driver; `make test` does it)"
        )
        if required:
            pytest.fail(f"SYMNAV_REQUIRE_BROWSER is set but {reason}")
        pytest.skip(reason)
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    flags = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,2000")
    for flag in flags:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(120)
    driver.set_script_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()


@pytest.fixture(scope="session")
def tiny_predictors(tmp_path_factory) -> Path:
    """A folder of shipped predictors, ``<folder>/<arch>/seed<k>/``: both architectures, seeds 0 and 1, width 2
    (untrained, each seed its own initialisation)."""
    import torch

    from symnav.policy.predictor import GainUNet, PredictorConfig, save_predictor

    folder = tmp_path_factory.mktemp("predictors")
    for arch in ("p4-unet", "plain-unet"):
        for seed in (0, 1):
            torch.manual_seed(seed)
            save_predictor(folder / arch / f"seed{seed}", GainUNet(PredictorConfig(arch, width=2)))
    return folder
