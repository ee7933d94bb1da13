"""`counterpoise view` in a real browser: Debian's chromium, headless, with the network off."""

import json
import os
import re
import shutil
import subprocess
import tempfile

import pytest
import yaml
from PIL import Image, ImageChops

BIN = os.environ["COUNTERPOISE_BIN"]
CHROMIUM = shutil.which("chromium") or "chromium"


def cli(*args):
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """A short run on Mahru with a payload loaded during it, and its replay."""
    folder = tmp_path_factory.mktemp("view")
    (folder / "e.yaml").write_text(yaml.safe_dump({
        "duration": 1.0, "control_rate": 250,
        "plant": {"type": "simbody_humanoid", "simbody_humanoid": {
            "model": "mahru", "payloads": [{"time": 0.2, "name": "box", "mass": 2.0, "action": "load", "duration": 0.3}]}},
        "estimator": {"type": "static_wrench"},
        "controller": {"type": "com_zmp", "com_zmp": {"augmentation": True}},
        "log": {"every": 5},
    }))
    answer = cli("run", folder / "e.yaml", "--out", folder / "run")
    assert answer.returncode == 0, answer.stderr
    answer = cli("view", folder / "run", "--out", folder / "replay.html")
    assert answer.returncode == 0, answer.stderr
    return folder


def chromium(*args, url):
    profile = tempfile.mkdtemp()
    try:
        return subprocess.run(
            [CHROMIUM, "--headless=new", "--no-sandbox", "--no-first-run", "--disable-extensions",
             f"--user-data-dir={profile}", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             # The network off: no name resolves and every connection goes to a closed port.
             "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=http://127.0.0.1:9",
             "--window-size=900,900", "--virtual-time-budget=8000", *args, url],
            capture_output=True, text=True, timeout=120)
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def test_the_page_has_no_network_references(replay):
    page = (replay / "replay.html").read_text()
    assert "default-src 'none'" in page
    references = re.findall(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//|url\(\s*["']?(?:https?:)?//|@import""", page)
    assert references == []


def test_it_loads_without_errors_or_requests_and_scrubbing_moves_the_cursors(replay):
    answer = chromium("--dump-dom", url=(replay / "replay.html").as_uri() + "#selftest")
    found = re.search(r'<pre id="selftest">(.*?)</pre>', answer.stdout, re.S)
    assert found, answer.stderr[-2000:]
    result = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert result["ready"] and result["frames"] > 10
    assert result["problems"] == []
    assert result["resources"] == []
    for start, end in zip(result["cursor_start"], result["cursor_end"]):
        assert end > start + 100, (start, end)


def test_screenshots_at_two_times_show_the_robot_in_different_poses(replay):
    shots = []
    for t in ("0", "0.9"):
        png = replay / f"shot_{t}.png"
        answer = chromium(f"--screenshot={png}", url=(replay / "replay.html").as_uri() + f"#t={t}")
        assert png.is_file(), answer.stderr[-2000:]
        shots.append(Image.open(png).convert("RGB"))
    width, height = shots[0].size
    scene = (0, 0, width, int(0.55 * height))  # the 3-D view, above the bar and the plots
    background = Image.new("RGB", (scene[2], scene[3]), (0xdf, 0xe3, 0xe8))
    for shot in shots:
        drawn = ImageChops.difference(shot.crop(scene), background).convert("L").point(lambda v: 255 if v > 40 else 0)
        assert drawn.histogram()[255] > 2000, "the robot is not drawn"
    moved = ImageChops.difference(shots[0].crop(scene), shots[1].crop(scene)).convert("L").point(lambda v: 255 if v > 40 else 0)
    assert moved.histogram()[255] > 50, "the two times show the same picture"


def test_bad_input_is_refused_with_exit_2_and_nothing_written(replay, tmp_path):
    answer = cli("view", tmp_path, "--out", tmp_path / "x.html")
    assert answer.returncode == 2 and "manifest.json" in answer.stderr
    assert not (tmp_path / "x.html").exists()
    # A trace without the base orientation: a run of an older Counterpoise.
    old = tmp_path / "old"
    shutil.copytree(replay / "run", old)
    lines = (old / "trace.csv").read_text().splitlines()
    header = lines[0].split(",")
    keep = [i for i, name in enumerate(header) if not name.startswith("base_q")]
    (old / "trace.csv").write_text("\n".join(",".join(row.split(",")[i] for i in keep) for row in lines) + "\n")
    answer = cli("view", old, "--out", tmp_path / "old.html")
    assert answer.returncode == 2
    assert "missing base_qw, base_qx, base_qy, base_qz" in answer.stderr and "run it again" in answer.stderr
    assert not (tmp_path / "old.html").exists()
    answer = cli("view", replay / "run", "--out", tmp_path / "no" / "x.html")
    assert answer.returncode == 2 and "does not exist" in answer.stderr


def test_primitives_of_the_urdf_are_drawn_and_links_without_them_as_their_inertia(tmp_path):
    models = os.path.join(os.environ["COUNTERPOISE_SOURCE_DIR"], "plants", "models")
    shutil.copy(os.path.join(models, "mahru.yaml"), tmp_path)
    urdf = open(os.path.join(models, "mahru.urdf")).read()
    pelvis = '<link name="pelvis">'
    assert pelvis in urdf
    urdf = urdf.replace(pelvis, pelvis + '<visual><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.3 0.1"/></geometry></visual>'
                        '<collision><geometry><sphere radius="0.5"/></geometry></collision>', 1)
    foot = '<link name="l_foot">'
    assert foot in urdf
    urdf = urdf.replace(foot, foot + '<collision><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision>', 1)
    (tmp_path / "mahru.urdf").write_text(urdf)
    (tmp_path / "e.yaml").write_text(yaml.safe_dump({
        "duration": 0.05, "control_rate": 200,
        "plant": {"type": "simbody_humanoid", "simbody_humanoid": {"model": str(tmp_path / "mahru.yaml")}},
        "controller": {"type": "hold_posture"}}))
    assert cli("run", tmp_path / "e.yaml", "--out", tmp_path / "run").returncode == 0
    answer = cli("view", tmp_path / "run", "--out", tmp_path / "replay.html")
    assert answer.returncode == 0, answer.stderr
    page = (tmp_path / "replay.html").read_text()
    data = json.loads(re.search(r'<script type="application/json" id="replay-data">(.*?)</script>', page, re.S).group(1))
    drawn = {}
    for link in data["links"]:
        drawn.setdefault(link["name"], []).append((link["kind"], link["from"], link["size"]))
    assert drawn["pelvis"] == [("box", "visual or collision", [0.2, 0.3, 0.1])]  # the visual, not the collision
    assert drawn["l_foot"] == [("cylinder", "visual or collision", [0.04, 0.04, 0.2])]
    assert drawn["r_foot"][0][:2] == ("box", "inertia")
    result = chromium("--dump-dom", url=(tmp_path / "replay.html").as_uri() + "#selftest")
    found = re.search(r'<pre id="selftest">(.*?)</pre>', result.stdout, re.S)
    assert found and json.loads(found.group(1).replace("&quot;", '"'))["problems"] == []
