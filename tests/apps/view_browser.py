#!/usr/bin/env python3
"""Drives a replay page of `etdmpc view` in headless Chromium over the DevTools protocol.

Usage: view_browser.py PAGE.html RECORD.json --screenshot OUT.png
       view_browser.py PAGE.html --first-frame     (prints window.etdmpcView.firstFrameMs)

Checks, and exits 1 naming every failure: the page reports no console error and throws no
exception; after seek(t) at several update instants, drawnPositions() equals the record's states
at those instants to 1e-6 m; the canvas pixel at each UAV's drawn position (where no other glyph
is near) is that UAV's colour; play() moves the time on and pause() holds it; a PNG screenshot
of the page where the formation passes nearest the first passage's zone (or at the middle of
the flight) is written. Synchronisation is by polling etdmpcView.ready with a
timeout, never by sleeping a fixed time. Needs Debian's chromium and python3-websocket
(scripts/bootstrap installs both); without them it fails saying so.
"""
import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

TIMEOUT_S = 90  # generous: a cold Chromium on a loaded two-core machine
WIDTH, HEIGHT = 1280, 900  # the window, in CSS pixels at device pixel ratio 1


def fail_setup(message):
    print("FAILED: " + message, file=sys.stderr)
    sys.exit(1)


try:
    import websocket  # Debian's python3-websocket
except ImportError:
    fail_setup("python3-websocket is not installed (scripts/bootstrap installs it: "
               "apt-get install python3-websocket)")


def chromium_binary():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    fail_setup("chromium is not installed; the replay test needs a real browser "
               "(scripts/bootstrap installs it: apt-get install chromium)")


def wait_for(what, probe, timeout=TIMEOUT_S):
    """Polls probe() until it returns something true; fails after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while True:
        value = probe()
        if value:
            return value
        if time.monotonic() > deadline:
            fail_setup("timed out after %d s waiting for %s" % (timeout, what))
        time.sleep(0.05)


class Browser:
    """One headless Chromium with a private profile, and a DevTools session on its page."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="etdmpc-view-chromium-")
        args = [chromium_binary(), "--headless=new", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions", "--mute-audio",
                "--remote-debugging-port=0", "--user-data-dir=" + self.profile,
                "--window-size=%d,%d" % (WIDTH, HEIGHT), "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium refuses to run as root with its sandbox
        self.log = open(os.path.join(self.profile, "chromium.log"), "w")
        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        port_file = os.path.join(self.profile, "DevToolsActivePort")

        def port():
            if self.process.poll() is not None:
                self.log.flush()
                with open(os.path.join(self.profile, "chromium.log")) as f:
                    fail_setup("chromium exited with %s: %s" % (self.process.returncode,
                                                                f.read()[-2000:]))
            try:
                with open(port_file) as f:
                    first = f.readline().strip()
                return first if first.isdigit() else None
            except OSError:
                return None

        self.port = wait_for("Chromium's DevTools port", port)

        def page_socket():
            try:
                with urllib.request.urlopen("http://127.0.0.1:%s/json/list" % self.port) as r:
                    targets = json.load(r)
            except OSError:
                return None
            pages = [t for t in targets if t.get("type") == "page"]
            return pages[0]["webSocketDebuggerUrl"] if pages else None

        self.ws = websocket.create_connection(wait_for("a page target", page_socket),
                                              timeout=TIMEOUT_S, suppress_origin=True)
        self.next_id = 0
        self.problems = []  # console errors and exceptions, as they arrive

    def _event(self, message):
        method = message.get("method")
        params = message.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = params["exceptionDetails"]
            text = d.get("exception", {}).get("description") or d.get("text")
            self.problems.append("exception: %s" % text)
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            args = [a.get("value", a.get("description", "")) for a in params.get("args", [])]
            self.problems.append("console.%s: %s" % (params["type"], " ".join(map(str, args))))
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            self.problems.append("log: %s" % params["entry"].get("text"))

    def call(self, method, **params):
        self.next_id += 1
        mine = self.next_id
        self.ws.send(json.dumps({"id": mine, "method": method, "params": params}))
        while True:
            message = json.loads(self.ws.recv())
            if message.get("id") == mine:
                if "error" in message:
                    fail_setup("%s: %s" % (method, message["error"]))
                return message.get("result", {})
            self._event(message)

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            d = result["exceptionDetails"]
            raise RuntimeError("%s: %s" % (expression, d.get("exception", {}).get(
                "description", d.get("text"))))
        return result["result"].get("value")

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:  # already gone: nothing to close
            pass
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


class Checks:
    """Named pass/fail checks: each failure is printed as it happens; summary() prints the counts
    and returns the exit code (0: all passed)."""

    def __init__(self):
        self.passes = 0
        self.failures = []

    def __call__(self, name, ok):
        if ok:
            self.passes += 1
        else:
            self.failures.append(name)
            print("FAILED: " + name)

    def summary(self):
        print("%d passed, %d failed" % (self.passes, len(self.failures)))
        return 0 if not self.failures else 1


def open_page(browser, page):
    browser.call("Runtime.enable")
    browser.call("Log.enable")
    browser.call("Page.enable")
    browser.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT,
                 deviceScaleFactor=1, mobile=False)
    browser.call("Page.navigate", url="file://" + os.path.abspath(page))
    wait_for("window.etdmpcView.ready", lambda: browser.evaluate(
        "!!(window.etdmpcView && window.etdmpcView.ready)") or browser.problems)
    if not browser.evaluate("!!(window.etdmpcView && window.etdmpcView.ready)"):
        fail_setup("the page did not get ready: %s" % browser.problems)


def save_screenshot(browser, path):
    """The whole page, the charts below the fold included, as PNG."""
    size = browser.call("Page.getLayoutMetrics")["cssContentSize"]
    # The window's width: captured beyond the viewport the page has no scrollbar, and the
    # content is as wide as the window.
    clip = {"x": 0, "y": 0, "width": max(size["width"], WIDTH), "height": size["height"],
            "scale": 1}
    image = base64.b64decode(browser.call("Page.captureScreenshot", format="png", clip=clip,
                                          captureBeyondViewport=True)["data"])
    with open(path, "wb") as f:
        f.write(image)
    return image


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("page")
    parser.add_argument("record", nargs="?")
    parser.add_argument("--screenshot")
    parser.add_argument("--first-frame", action="store_true")
    a = parser.parse_args()

    browser = Browser()
    check = Checks()

    try:
        started = time.monotonic()
        open_page(browser, a.page)
        if a.first_frame:
            ms = browser.evaluate("window.etdmpcView.firstFrameMs")
            script = browser.evaluate("window.etdmpcView.scriptMs")
            print("first frame: %.0f ms after navigation start, %.0f ms of it in the script "
                  "(%.1f s to ready over DevTools)" % (ms, script, time.monotonic() - started))
            frame = browser.evaluate("""(function () {
              var v = window.etdmpcView, ts = v.times, n = 40, start = performance.now();
              for (var k = 0; k < n; k++) v.seek(ts[0] + (ts[ts.length - 1] - ts[0]) * k / n);
              return (performance.now() - start) / n;
            })()""")
            print("a frame (seek and draw, map and charts): %.1f ms on average over 40" % frame)
            if a.screenshot:
                save_screenshot(browser, a.screenshot)
            check("no console error or exception: %s" % browser.problems, not browser.problems)
            return 0 if not check.failures else 1

        with open(a.record) as f:
            record = json.load(f)
        agents = record["agents"]
        n = len(agents)
        instants = len(agents[0]["steps"])
        times = browser.evaluate("window.etdmpcView.times")
        check("times are the record's instants",
              times == [s["t"] for s in agents[0]["steps"]])
        passages = record["summary"].get("passages") or []
        # The screenshot: where the formation's centroid passes nearest the first passage's
        # zone, the formation split round it (the middle of the flight without a passage).
        shot = instants // 2
        if passages:
            zone = record["scenario"]["zones"][passages[0]["zone"]]["center"]

            def distance(k):
                cx = sum(ag["steps"][k]["state"][0] for ag in agents) / n
                cy = sum(ag["steps"][k]["state"][1] for ag in agents) / n
                return (cx - zone[0]) ** 2 + (cy - zone[1]) ** 2

            inside = [k for k in range(instants)
                      if passages[0]["entry_s"] <= times[k] <= passages[0]["exit_s"]]
            if inside:
                shot = min(inside, key=distance)
        picks = sorted({0, instants // 4, instants // 2, (3 * instants) // 4, instants - 1, shot})

        colour_checks = 0
        for k in picks:
            t = times[k]
            got = browser.evaluate("window.etdmpcView.seek(%r)" % t)
            check("seek(%r) lands on %r (got %r)" % (t, t, got), got == t)
            drawn = browser.evaluate("window.etdmpcView.drawnPositions()")
            check("%d positions drawn at t = %r" % (n, t), len(drawn) == n)
            for i, agent in enumerate(agents):
                state = agent["steps"][k]["state"]
                dx = abs(drawn[i][0] - state[0])
                dy = abs(drawn[i][1] - state[1])
                check("UAV %s at t = %r drawn at the record's state (off by %g, %g m)"
                      % (agent["id"], t, dx, dy), dx <= 1e-6 and dy <= 1e-6)
            # The formation in view, then the pixel under each UAV that no other glyph is near.
            browser.evaluate("window.etdmpcView.fitFormation()")
            pixels = browser.evaluate("""(function () {
              var v = window.etdmpcView, c = v.canvas, ctx = c.getContext('2d');
              var scale = c.width / c.clientWidth;
              return v.drawnPositions().map(function (p, i) {
                var q = v.worldToPixel(p[0], p[1]);
                var x = Math.floor(q[0] * scale), y = Math.floor(q[1] * scale);
                var inside = x >= 0 && y >= 0 && x < c.width && y < c.height;
                return {q: q, inside: inside, colour: v.colorOf(i),
                        pixel: inside ? Array.from(ctx.getImageData(x, y, 1, 1).data) : null};
              });
            })()""")
            for i, p in enumerate(pixels):
                near = any(j != i and abs(o["q"][0] - p["q"][0]) < 24 and
                           abs(o["q"][1] - p["q"][1]) < 24 for j, o in enumerate(pixels))
                lost = agents[i]["steps"][k].get("fault") == "lost"  # drawn grey
                if not p["inside"] or near or lost:
                    continue
                colour_checks += 1
                diff = max(abs(p["pixel"][c] - p["colour"][c]) for c in range(3))
                check("pixel under UAV %s at t = %r is its colour %s (got %s)"
                      % (agents[i]["id"], t, p["colour"], p["pixel"][:3]), diff <= 2)
        check("the colour of at least %d glyphs was checked (got %d)" % (n, colour_checks),
              colour_checks >= n)

        # Between two instants the drawn position lies on the segment between the two states.
        if instants > 1:
            k = instants // 2 - 1
            mid = 0.5 * (times[k] + times[k + 1])
            browser.evaluate("window.etdmpcView.seek(%r)" % mid)
            drawn = browser.evaluate("window.etdmpcView.drawnPositions()")
            for i, agent in enumerate(agents):
                s0, s1 = agent["steps"][k]["state"], agent["steps"][k + 1]["state"]
                ex = abs(drawn[i][0] - 0.5 * (s0[0] + s1[0]))
                ey = abs(drawn[i][1] - 0.5 * (s0[1] + s1[1]))
                check("UAV %s half-way between two instants is drawn half-way" % agent["id"],
                      ex <= 1e-6 and ey <= 1e-6)

        # Playback: from the start, time moves on its own (polled, as everything here), and
        # pausing holds it.
        browser.evaluate("window.etdmpcView.seek(%r); window.etdmpcView.play()" % times[0])
        moved = wait_for("playback to move the time", lambda: browser.evaluate(
            "window.etdmpcView.time() > %r" % times[0]))
        browser.evaluate("window.etdmpcView.pause()")
        held = browser.evaluate("window.etdmpcView.time()")
        check("play moves the time on", moved)
        # Two animation frames later (a promise the page resolves, not a sleep).
        later = browser.evaluate(
            "new Promise(function (done) { requestAnimationFrame(function () {"
            " requestAnimationFrame(function () { done(window.etdmpcView.time()); }); }); })")
        check("the time holds when paused (%r, then %r)" % (held, later), later == held)

        if a.screenshot:
            browser.evaluate("window.etdmpcView.seek(%r)" % times[shot])
            browser.evaluate("window.etdmpcView.fitFormation()")
            image = save_screenshot(browser, a.screenshot)
            check("the screenshot is a PNG", image[:8] == b"\x89PNG\r\n\x1a\n")
            print("screenshot at t = %r s: %s" % (times[shot], a.screenshot))
        # Events that arrived after the last call.
        browser.evaluate("0")
        check("no console error or exception: %s" % browser.problems, not browser.problems)
    finally:
        browser.close()
    return check.summary()


if __name__ == "__main__":
    sys.exit(main())
