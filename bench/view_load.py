#!/usr/bin/python3
"""Seconds from navigation until a `ndtslam view` page says it is ready, in headless Chromium
(software WebGL), driven over the DevTools protocol on a pipe (--remote-debugging-pipe: JSON
messages ended by NUL on fds 3 and 4). Real time: no virtual time budget.

usage: bench/view_load.py VIEW.html [VIEW.html ...]"""
import json
import os
import subprocess
import sys
import time


class DevTools:
    def __init__(self):
        to_chrome_r, self.to_chrome = os.pipe()
        self.from_chrome, from_chrome_w = os.pipe()
        # Copies above 4, so that putting them on 3 and 4 in the child overwrites neither.
        child_in, child_out = os.dup(to_chrome_r), os.dup(from_chrome_w)

        def fds():  # Chromium reads commands on fd 3 and writes replies on fd 4
            os.dup2(child_in, 3)
            os.dup2(child_out, 4)

        self.proc = subprocess.Popen(
            ["chromium", "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--window-size=1280,800", "--remote-debugging-pipe", "about:blank"],
            preexec_fn=fds, close_fds=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for fd in (to_chrome_r, from_chrome_w, child_in, child_out):
            os.close(fd)
        self.next_id, self.buffer = 0, b""

    def call(self, method, session=None, **params):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self.to_chrome, json.dumps(msg).encode() + b"\0")
        while True:
            while b"\0" not in self.buffer:
                chunk = os.read(self.from_chrome, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the pipe")
                self.buffer += chunk
            raw, self.buffer = self.buffer.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self.next_id:
                return reply.get("result", {})

    def close(self):
        self.proc.kill()
        self.proc.wait()


def seconds_to_ready(page):
    tools = DevTools()
    try:
        target = tools.call("Target.createTarget", url="about:blank")["targetId"]
        session = tools.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        start = time.monotonic()
        tools.call("Page.navigate", session, url="file://" + os.path.abspath(page))
        while True:
            title = tools.call("Runtime.evaluate", session, expression="document.title")["result"].get("value", "")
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
