#!/usr/bin/python3
"""Seconds from navigation until a `ndtslam view` page says it is ready, in headless Chromium
(software WebGL), driven over the DevTools protocol on a pipe (--remote-debugging-pipe: JSON
messages ended by NUL on fds 3 and 4). Real time: no virtual time budget.

usage: bench/view_load.py VIEW.html [VIEW.html ...]"""
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "view"))
from devtools import DevTools  # noqa: E402


def seconds_to_ready(page):
    tools = DevTools()
    try:
        start = time.monotonic()
        session = tools.open("file://" + os.path.abspath(page))
        while True:
            title = tools.evaluate(session, "document.title") or ""
            if title.startswith("ndtslam view: ready") or title.startswith("ndtslam view: error"):
                return time.monotonic() - start, title
            if time.monotonic() - start > 120:
                return float("nan"), title
            time.sleep(0.02)  # polling the page's title (a benchmark, not a test)
    finally:
        tools.close()


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for page in sys.argv[1:]:
        runs = [seconds_to_ready(page) for _ in range(3)]
        times = sorted(t for t, _ in runs)
        print("%s: %.2f MB, ready after %.2f s (median of 3; %s)" % (
            page, os.path.getsize(page) / 1e6, times[1], runs[-1][1]))
