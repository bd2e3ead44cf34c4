#!/usr/bin/env python3
"""Opens an HTML report in headless Chromium (DevTools protocol over --remote-debugging-pipe, no
port, no network) and checks what a reader would see:
  * no console error, no uncaught exception, no request other than file:, data: or about:;
  * every in-page link (href="#x") has its target element;
  * every chart (figure svg) is laid out with a non-trivial size and, in a screenshot of its box,
    is not blank: >= 2 % of its pixels differ from white and >= 3 distinct colours appear.
Usage: report_browser_check.py CHROMIUM PAGE.html WORKDIR
Prints a JSON summary; exit 0 = all checks passed, 1 = a check failed, 2 = the browser did not run."""
import base64, json, os, struct, subprocess, sys, time, zlib


def decode_png(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), "unsupported PNG format %d/%d" % (depth, ctype)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 4 if ctype == 6 else 3
    raw, stride, rows, prev, i = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp), 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, bpp, rows


def ink(png):
    w, h, bpp, rows = decode_png(png)
    colours, non_white = set(), 0
    for line in rows:
        for x in range(0, w * bpp, bpp):
            r, g, b = line[x], line[x + 1], line[x + 2]
            if r < 235 or g < 235 or b < 235:
                non_white += 1
            colours.add((r >> 4, g >> 4, b >> 4))
    return non_white / max(1, w * h), len(colours)


class Browser:
    def __init__(self, exe, workdir):
        to_child_r, self.to_child_w = os.pipe()
        self.from_child_r, from_child_w = os.pipe()
        profile = os.path.join(workdir, "chromium-profile")
        args = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
                "--user-data-dir=" + profile, "--no-first-run", "--no-default-browser-check",
                "--disable-extensions", "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--disable-default-apps", "--disable-breakpad", "--metrics-recording-only",
                "--disable-domain-reliability", "--disable-client-side-phishing-detection",
                # No name resolves and no proxy is used: nothing can leave the machine.
                "--host-resolver-rules=MAP * ~NOTFOUND", "--no-proxy-server", "about:blank"]

        # Chromium reads fd 3 and writes fd 4. Popen closes every fd not in pass_fds after preexec_fn,
        # so 3 and 4 themselves are kept; the copies (os.dup: above every inherited fd) let neither
        # dup2 clobber the other pipe end.
        def fds():
            r, w = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(r, 3)
            os.dup2(w, 4)
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=open(os.path.join(workdir, "chromium.log"), "wb"),
                                     preexec_fn=fds, pass_fds=(3, 4))
        os.close(to_child_r)
        os.close(from_child_w)
        self.buf, self.next_id, self.events = b"", 0, []

    def _read(self, deadline):
        while b"\0" not in self.buf:
            if time.time() > deadline:
                raise TimeoutError("no answer from chromium")
            chunk = os.read(self.from_child_r, 1 << 20)
            if not chunk:
                raise EOFError("chromium closed the pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, session=None, timeout=60):
        self.next_id += 1
        m = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            m["sessionId"] = session
        os.write(self.to_child_w, json.dumps(m).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            r = self._read(deadline)
            if r.get("id") == self.next_id:
                if "error" in r:
                    raise RuntimeError("%s: %s" % (method, r["error"]))
                return r.get("result", {})
            self.events.append(r)

    def wait_event(self, method, timeout=60):
        deadline = time.time() + timeout
        for e in self.events:
            if e.get("method") == method:
                return e
        while True:
            r = self._read(deadline)
            self.events.append(r)
            if r.get("method") == method:
                return r

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


LAYOUT_JS = """JSON.stringify({
  charts: Array.from(document.querySelectorAll('figure svg')).map(s => {
    const r = s.getBoundingClientRect();
    return {x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height,
            figure: s.closest('figure').id};
  }),
  broken_links: Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'))
      .filter(h => !h.startsWith('#') || !document.getElementById(decodeURIComponent(h.slice(1)))),
  n_links: document.querySelectorAll('a[href]').length,
  title: document.title
})"""


def main():
    exe, page, workdir = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
    try:
        b = Browser(exe, workdir)
        target = b.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        s = b.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    except Exception as e:
        print(json.dumps({"browser_error": str(e)}))
        return 2
    failures, summary = [], {}
    try:
        for domain in ("Page", "Runtime", "Log", "Network"):
            b.call(domain + ".enable", session=s)
        b.call("Emulation.setDeviceMetricsOverride",
               {"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session=s)
        b.call("Page.navigate", {"url": "file://" + page}, session=s)
        b.wait_event("Page.loadEventFired", timeout=120)
        layout = json.loads(b.call("Runtime.evaluate", {"expression": LAYOUT_JS, "returnByValue": True},
                                   session=s)["result"]["value"])
        summary["title"], summary["n_links"] = layout["title"], layout["n_links"]
        summary["n_charts"], summary["charts"] = len(layout["charts"]), []
        if layout["broken_links"]:
            failures.append("links without a target: %s" % layout["broken_links"][:10])
        for c in layout["charts"]:
            if c["w"] < 100 or c["h"] < 80:
                failures.append("chart %s laid out at %.0f x %.0f px" % (c["figure"], c["w"], c["h"]))
                continue
            shot = b.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True,
                                                     "clip": {"x": c["x"], "y": c["y"], "width": c["w"],
                                                              "height": c["h"], "scale": 1}}, session=s)
            frac, colours = ink(base64.b64decode(shot["data"]))
            summary["charts"].append({"figure": c["figure"], "ink": round(frac, 4), "colours": colours})
            if frac < 0.02 or colours < 3:
                failures.append("chart %s looks blank (%.4f of pixels inked, %d colours)" % (c["figure"], frac, colours))
        time.sleep(0.5)  # late console messages
        b.call("Runtime.evaluate", {"expression": "1"}, session=s)
        for e in b.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Log.entryAdded" and p["entry"].get("level") == "error":
                failures.append("console error: " + p["entry"].get("text", ""))
            elif m == "Runtime.exceptionThrown":
                failures.append("exception: " + json.dumps(p.get("exceptionDetails", {}))[:300])
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                failures.append("console.%s called" % p.get("type"))
            elif m == "Network.requestWillBeSent":
                url = p["request"]["url"]
                if not url.startswith(("file:", "data:", "about:")):
                    failures.append("network request: " + url)
    except Exception as e:
        failures.append("protocol: %s" % e)
    finally:
        b.close()
    summary["failures"] = failures
    print(json.dumps(summary, indent=1))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
