"""Headless Chromium for the tests that look at a page (the report, the dashboard): Debian's
chromium driven by Selenium through Debian's chromedriver, nothing downloaded, and a pixel
count for checking that a chart has drawn."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

__all__ = ["browser", "pixels_near"]


def browser(width: int = 1200, height: int = 1600):
    """A headless Chrome WebDriver (the caller quits it); skips when the browser is missing,
    and fails when the run requires it (``INTERCHANGE_REQUIRE`` names ``chromium``)."""
    required = "chromium" in os.environ.get("INTERCHANGE_REQUIRE", "")
    missing = [p for p in ("/usr/bin/chromium", "/usr/bin/chromedriver") if not Path(p).exists()]
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError as exc:
        missing.append(f"selenium ({exc})")
    if missing:
        if required:
            pytest.fail(f"the browser test is required in this run but {missing} are missing")
        pytest.skip(f"{missing} not installed")
    os.environ["SE_OFFLINE"] = "true"   # Selenium Manager must not look for a driver online
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync",
                 f"--window-size={width},{height}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def pixels_near(png: bytes, hex_colour: str, tolerance: float = 0.06) -> int:
    """How many pixels of a PNG are within ``tolerance`` (per channel, 0-1) of a colour."""
    from io import BytesIO

    import matplotlib.image
    image = matplotlib.image.imread(BytesIO(png), format="png")[..., :3]
    rgb = np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int((np.abs(image - rgb).max(axis=2) < tolerance).sum())
