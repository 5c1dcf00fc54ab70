"""Headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe: JSON
messages ended by NUL, commands on the child's fd 3, replies on its fd 4). Used by the viewer's
test (a click on the page) and by bench/view_load.py (real-time load)."""
import json
import os
import subprocess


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

    def open(self, url, width=None, height=None):
        """A new tab at `url` (with a viewport of width x height); its session for call()."""
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        if width:
            self.call("Emulation.setDeviceMetricsOverride", session, width=width, height=height, deviceScaleFactor=1,
                      mobile=False)
        self.call("Page.navigate", session, url=url)
        return session

    def evaluate(self, session, expression, await_promise=False):
        reply = self.call("Runtime.evaluate", session, expression=expression, awaitPromise=await_promise)
        return reply["result"].get("value")

    def wait_until_ready(self, session):
        """The page's title once it says ready or error, waited for inside the page."""
        return self.evaluate(session, "new Promise((done) => { const check = () => "
                                      "document.title.startsWith('ndtslam view: re') || "
                                      "document.title.startsWith('ndtslam view: error') ? done(document.title) : "
                                      "setTimeout(check, 20); check(); })", await_promise=True)

    def click(self, session, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", session, type=kind, x=x, y=y, button="left", clickCount=1)
