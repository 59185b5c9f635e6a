"""The track studio in a real headless browser (Debian's chromium driven by Playwright), against the
`griplimit studio` server that `cargo test` built: select a segment, change its radius, see the
length and QSS time change, see the error of an impossible radius, undo, test-drive, save, and load
the saved file with `griplimit track`; then bad requests, which must change nothing on disk."""

import json
import os
import pathlib
import re
import shutil
import subprocess
import urllib.error
import urllib.request

import pytest
from playwright.sync_api import expect, sync_playwright

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("GRIPLIMIT_BIN", ROOT / "target" / "debug" / "griplimit"))
CHROMIUM = os.environ.get("CHROMIUM", shutil.which("chromium") or "/usr/bin/chromium")


@pytest.fixture
def studio(tmp_path):
    """A studio on a copy of the oval in a tracks folder of its own; yields (url, tracks folder)."""
    tracks = tmp_path / "tracks"
    tracks.mkdir()
    shutil.copy(ROOT / "tracks" / "oval.toml", tracks / "oval.toml")
    proc = subprocess.Popen(
        [str(BIN), "studio", str(tracks / "oval.toml"), "--port", "0", "--tracks-dir", str(tracks)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    line = proc.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    assert m, f"no address in {line!r}"
    try:
        yield f"http://127.0.0.1:{m.group(1)}", tracks
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def post(url, body: bytes):
    req = urllib.request.Request(url, data=body, headers={"content-type": "application/json"})
    try:
        with urllib.request.urlopen(req) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


def number(text: str) -> float:
    return float(text.split()[0])


def test_edit_a_radius_see_the_consequences_undo_drive_and_save(studio):
    url, tracks = studio
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page()
        page.goto(url)
        expect(page.locator("#length")).to_have_text("677.0 m", timeout=20000)
        qss0 = number(page.locator("#qss-line").inner_text())
        assert 15 < qss0 < 40
        # the oval's first turn, selected in the list; its radius is in the form
        page.locator('#segments div[data-index="1"]').click()
        expect(page.locator("#f-radius_start_m")).to_have_value("60")
        # the camera at the turn's middle, as the agent (84x84 upscaled 4x) and a person see it
        page.wait_for_function("document.getElementById('view-agent').naturalWidth === 336")
        page.wait_for_function("document.getElementById('view-people').naturalWidth === 336")
        # a wider first turn: the lap gets longer (π·1 m) and the QSS lap slower
        page.locator("#f-radius_start_m").fill("61")
        page.locator("#f-radius_start_m").press("Enter")
        expect(page.locator("#length")).to_have_text("680.1 m", timeout=20000)
        qss1 = number(page.locator("#qss-line").inner_text())
        assert qss1 != qss0
        expect(page.locator("#issues li")).to_have_count(0)
        # an impossible radius: an error naming the segment and the field
        page.locator("#f-radius_start_m").fill("2")
        page.locator("#f-radius_start_m").press("Enter")
        issue = page.locator("#issues li").first
        expect(issue).to_contain_text('segment[1] "turn1".radius_start_m', timeout=20000)
        expect(page.locator("#issues")).to_contain_text("turning circle")
        # undo brings back 61 m and a clean track; a click on the map selects a segment
        page.locator("#undo").click()
        expect(page.locator("#f-radius_start_m")).to_have_value("61")
        expect(page.locator("#length")).to_have_text("680.1 m", timeout=20000)
        expect(page.locator("#issues li")).to_have_count(0)
        # a test drive of the edited track by the baseline driver
        page.locator("#drive").click()
        expect(page.locator("#drive-result")).to_contain_text("lap", timeout=120000)
        expect(page.locator("#drive-result")).to_contain_text("clean")
        page.wait_for_function("document.getElementById('drive-plot').naturalWidth > 0", timeout=30000)
        # save: the previous version is kept beside it
        page.locator("#save").click()
        expect(page.locator("#save-result")).to_contain_text("saved", timeout=20000)
        browser.close()
    saved = tracks / "oval.toml"
    assert (tracks / "oval.toml.bak").read_text() == (ROOT / "tracks" / "oval.toml").read_text()
    text = saved.read_text()
    assert text.startswith("# A short, easy oval"), "the header comment stays"
    out = subprocess.run([str(BIN), "track", "--track", str(saved)], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "680.13 m" in out.stdout, out.stdout


def test_an_unchanged_save_is_byte_identical(studio):
    url, tracks = studio
    spec = json.load(urllib.request.urlopen(url + "/api/track"))["spec"]
    status, body = post(url + "/api/save", json.dumps({"spec": spec}).encode())
    assert status == 200, body
    assert json.loads(body)["unchanged"]
    assert (tracks / "oval.toml").read_bytes() == (ROOT / "tracks" / "oval.toml").read_bytes()


def test_bad_requests_get_a_4xx_and_change_nothing(studio):
    url, tracks = studio
    before = {p.name: p.read_bytes() for p in tracks.iterdir()}
    spec = json.load(urllib.request.urlopen(url + "/api/track"))["spec"]
    cases = [
        ("/api/evaluate", b"{not json", 400, "request body"),
        ("/api/evaluate", json.dumps({"spec": spec, "extra": 1}).encode(), 422, "unknown field `extra`"),
        ("/api/save", json.dumps({"spec": {**spec, "wheels": 3}}).encode(), 422, "unknown field `wheels`"),
        ("/api/save", json.dumps({"spec": spec, "file": "../escape.toml"}).encode(), 400, "inside the tracks folder"),
        ("/api/save", json.dumps({"spec": spec, "file": "/etc/x.toml"}).encode(), 400, "inside the tracks folder"),
        ("/api/save", b"x" * (2 << 20), 413, ""),
        ("/api/drive", json.dumps({"driver": "robot"}).encode(), 422, "unknown variant `robot`"),
    ]
    broken = json.loads(json.dumps(spec))
    broken["segment"][1]["radius_start_m"] = -5
    cases.append(("/api/save", json.dumps({"spec": broken}).encode(), 422, "radius_start_m"))
    for path, body, code, needle in cases:
        status, text = post(url + path, body)
        assert status == code, (path, status, text)
        assert needle in text, (path, text)
    status, text = post(url + "/api/evaluate", json.dumps({"spec": broken}).encode())
    assert status == 200 and not json.loads(text)["ok"]
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(url + "/api/view/agent.png?s_m=abc")
    assert e.value.code == 400
    after = {p.name: p.read_bytes() for p in tracks.iterdir()}
    assert after == before
    assert not (tracks.parent / "escape.toml").exists()
