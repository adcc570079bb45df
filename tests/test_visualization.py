"""Meshcat: the scene a run draws, and its replay.html played in a real headless Chromium.

The browser test starts Debian's `chromium` through `chromedriver` (selenium) itself, with the
network cut off, opens the replay from a file:// URL and reads the three.js scene of the Meshcat
viewer (`window.viewer`): every illustrated body of the plant is in it, the recorded poses at two
instants are the plant's forward kinematics of the logged configuration, the triads and the force
arrow are the logged operational frame and wrench, the animation advances when played, and the
rendered picture shows the robot.
"""

import io
import json
import re
import shutil
import tempfile
import time

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.systems.analysis import Simulator

from opspace.diagrams.builder import build_diagram, reference_lookahead
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import load_scenario
from opspace.diagrams.visualization import FORCES_PATH, FRAMES_PATH, MakeMeshcat, force_drawing_scale

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # WebGL without a GPU: Chromium's software renderer, which it no longer falls back to silently.
    "--enable-unsafe-swiftshader",
    # No name resolves and every connection goes to a closed port: the page gets no network.
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--proxy-server=127.0.0.1:9",
    "--window-size=960,720",
]


def illustrated_frame_paths(built) -> list[str]:
    """The Meshcat path of every SceneGraph frame that holds illustration geometry.

    MeshcatVisualizer draws frame `a::b::c` at `/drake/visualizer/a/b/c`; read independently here
    from the SceneGraph's inspector of the built diagram.
    """
    scene_graph = built.diagram.GetSubsystemByName("scene_graph")
    inspector = scene_graph.model_inspector()
    paths = []
    for frame_id in inspector.GetAllFrameIds():
        if frame_id == inspector.world_frame_id():
            continue
        if inspector.NumGeometriesForFrameWithRole(frame_id, Role.kIllustration) > 0:
            paths.append("/drake/visualizer/" + inspector.GetName(frame_id).replace("::", "/"))
    return sorted(paths)


@pytest.mark.parametrize(
    "name, expected",
    [
        ("puma_surface_force", ["/drake/visualizer/puma/puma560/link3", "/drake/visualizer/table/table_top"]),
        ("dual_puma_object", ["/drake/visualizer/left/puma560/link6", "/drake/visualizer/box/box/box"]),
    ],
)
def test_the_scene_holds_the_robots_the_object_and_the_table(name, expected):
    scenario = load_scenario(name)
    meshcat = MakeMeshcat(live=False)
    built = build_diagram(scenario=scenario, meshcat=meshcat)
    simulator = Simulator(built.diagram)
    simulator.Initialize()  # MeshcatVisualizer sends the geometry at initialization
    paths = illustrated_frame_paths(built)
    # Every robot body with a visual, the object and the table: at least one path per model.
    assert set(expected) <= set(paths), paths
    for path in paths:
        assert meshcat.HasPath(path), path
    for frame in built.visualizer.frames.names:
        for kind in ("actual", "desired"):
            assert meshcat.HasPath(f"{FRAMES_PATH}/{frame}/{kind}/x")
    # A force arrow exactly for the force-controlled frame (the surface scenario's tool tip).
    has_force = name == "puma_surface_force"
    assert meshcat.HasPath(f"{FORCES_PATH}/tool_tip/measured/shaft") == has_force


def chromium_or_skip():
    """(webdriver module, chromium, chromedriver), or a skip naming what is missing."""
    try:
        from selenium import webdriver
    except ImportError:
        pytest.skip("selenium is not installed (pip install -e '.[test]')")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if chromium is None or driver is None:
        pytest.skip("no chromium/chromedriver on PATH (apt-get install chromium chromium-driver; .ci/run does)")
    return webdriver, chromium, driver


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """A short surface-force run written with its replay: the tip lands on the table at ~0.12 s
    and the normal force ramps up, so the arm, the triads and the force arrow all move."""
    out = tmp_path_factory.mktemp("replay")
    scenario = load_scenario("puma_surface_force", ["duration=0.5"])
    result = run_scenario(scenario, out)
    return scenario, result, out


@pytest.fixture(scope="module")
def browser(replay):
    webdriver, chromium, driver_path = chromium_or_skip()
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    profile = tempfile.mkdtemp(prefix="opspace-chromium-")
    for flag in [*CHROMIUM_FLAGS, f"--user-data-dir={profile}"]:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"performance": "ALL", "browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    try:
        # And DevTools' offline mode on top: any request the page made would fail.
        driver.set_network_conditions(offline=True, latency=0, download_throughput=0, upload_throughput=0)
        _, _, out = replay
        driver.get_log("performance")  # drop what the browser's start page requested
        driver.get((out / "replay.html").resolve().as_uri())
        deadline = time.monotonic() + 60.0
        while not driver.execute_script("return !!(window.viewer && window.viewer.animator.actions.length);"):
            if time.monotonic() > deadline:
                raise AssertionError("the Meshcat viewer did not load its animation within 60 s")
            time.sleep(0.2)
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


# Poses relative to the viewer's scene root (Meshcat turns Drake's z-up world to three.js' y-up
# above it): the 4×4 column-major elements of each named path at animation time `t`.
POSES_AT = """
const [t, paths] = arguments;
const animator = window.viewer.animator;
animator.pause();
animator.seek(t);
const root = window.viewer.scene_tree.object;
root.updateMatrixWorld(true);
const rootInverse = new MeshCat.THREE.Matrix4().copy(root.matrixWorld).invert();
const poses = {};
for (const path of paths) {
    const node = window.viewer.scene_tree.find(path.split("/").filter(s => s.length));
    poses[path] = new MeshCat.THREE.Matrix4().multiplyMatrices(rootInverse, node.object.matrixWorld).elements;
}
return poses;
"""

SCENE_PATHS = """
const out = [];
(function walk(node, path) {
    for (const [name, child] of Object.entries(node.children)) {
        out.push(path + "/" + name);
        walk(child, path + "/" + name);
    }
})(window.viewer.scene_tree, "");
return out;
"""


def as_matrix(elements) -> np.ndarray:
    return np.array(elements, dtype=float).reshape(4, 4).T  # three.js stores column-major


@pytest.mark.slow
def test_the_replay_needs_no_network_and_no_server(replay, browser):
    _, _, out = replay
    html = (out / "replay.html").read_text(encoding="utf-8")
    # StaticHtml inlines the viewer's scripts: no script or stylesheet is fetched from anywhere.
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.IGNORECASE)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?:", html, re.IGNORECASE)
    # What the page asked for while it loaded and played (DevTools' network log): its own file and
    # inline data only. Nothing failed to load either.
    requested = []
    for entry in browser.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] == "Network.requestWillBeSent":
            requested.append(message["params"]["request"]["url"])
    assert requested, "the network log recorded no request at all (not even the page)"
    assert all(url.startswith(("file:", "data:", "blob:")) for url in requested), requested
    resources = browser.execute_script("return performance.getEntriesByType('resource').map(e => e.name);")
    assert all(url.startswith(("file:", "data:", "blob:")) for url in resources), resources
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert not errors, errors


@pytest.mark.slow
def test_the_replay_shows_every_body_of_the_plant(replay, browser):
    _, result, _ = replay
    expected = illustrated_frame_paths(result.built)
    assert any("/puma560/link" in path for path in expected) and any("/table/" in path for path in expected)
    in_browser = set(browser.execute_script(SCENE_PATHS))
    missing = [path for path in expected if path not in in_browser]
    assert not missing, missing


@pytest.mark.slow
def test_the_replay_plays_the_logged_motion_triads_and_force(replay, browser):
    scenario, result, _ = replay
    built, log = result.built, result.log
    plant = built.plant
    instance = built.robots[0]
    context = plant.CreateDefaultContext()
    bodies = [plant.GetBodyByName(name, instance) for name in ("link2", "link6", "tool_tip")]
    body_paths = {body.name(): f"/drake/visualizer/puma/puma560/{body.name()}" for body in bodies}
    actual, desired = f"{FRAMES_PATH}/tool_tip/actual", f"{FRAMES_PATH}/tool_tip/desired"
    arrow = f"{FORCES_PATH}/tool_tip/measured"
    scale = force_drawing_scale(scenario)
    lookahead = reference_lookahead(scenario)
    previous = None
    # Two instants that are both recorded frames (k/64 s) and logged samples (multiples of 2 ms),
    # during the force ramp after the tip has landed (so the arrow's length changes too).
    for t in (0.25, 0.5):
        poses = browser.execute_script(POSES_AT, t, [*body_paths.values(), actual, desired, arrow])
        i = int(np.argmin(np.abs(log["time"] - t)))
        assert log["time"][i] == pytest.approx(t, abs=1e-9)
        plant.SetPositions(context, instance, log["q"][i])
        # The browser holds float32: 1e-5 m and 1e-5 (rotation entries) are ~100 float32 steps at
        # the arm's 1 m scale; a wrong frame, sample or body would be millimetres to metres off.
        for body in bodies:
            X_WB = plant.EvalBodyPoseInWorld(context, body).GetAsMatrix4()
            np.testing.assert_allclose(as_matrix(poses[body_paths[body.name()]]), X_WB, atol=1e-5, err_msg=body.name())
        X_WO = as_matrix(poses[actual])
        np.testing.assert_allclose(X_WO[:3, 3], log["p_measured"][i], atol=1e-5)
        # The desired triad is the reference the servo is given at that tick: one plant step ahead.
        X_WD = built.motion_trajectories[0].Evaluate(t + lookahead)
        X_WD_browser = as_matrix(poses[desired])
        np.testing.assert_allclose(X_WD_browser[:3, 3], X_WD[9:12], atol=1e-5)
        np.testing.assert_allclose(X_WD_browser[:3, :3], X_WD[0:9].reshape(3, 3), atol=1e-5)
        # The arrow: along f, scale·|f| long (its z axis, scaled), ending at the operational point.
        X_arrow = as_matrix(poses[arrow])
        f = log["force_measured"][i, 3:6]
        np.testing.assert_allclose(X_arrow[:3, 3] + X_arrow[:3, 2], log["p_measured"][i], atol=2e-5)
        np.testing.assert_allclose(X_arrow[:3, 2], scale * f, atol=1e-5 + 1e-5 * scale * np.linalg.norm(f))
        if previous is not None:
            # The scene moved between the two instants: the arm, and the force grew.
            assert np.linalg.norm(X_WO[:3, 3] - previous[0]) > 1e-4
            assert np.linalg.norm(f) > previous[1] + 1.0
        previous = (X_WO[:3, 3], np.linalg.norm(f))


@pytest.mark.slow
def test_the_replay_animation_advances_when_played(browser):
    browser.execute_script("window.viewer.animator.reset();")
    first = browser.execute_script("return window.viewer.animator.mixer.time;")
    browser.execute_script("window.viewer.animator.play();")
    # Played in real time (clamped at the 0.5 s end): the mixer's clock moves forward. On a
    # loaded machine the browser's frames come late, so poll for up to 10 s instead of sleeping
    # a fixed 0.5 s.
    deadline, second = time.monotonic() + 10.0, first
    while time.monotonic() < deadline and second <= first + 0.05:
        time.sleep(0.1)
        second = browser.execute_script("return window.viewer.animator.mixer.time;")
    assert second > first + 0.05, (first, second)


@pytest.mark.slow
def test_the_replay_screenshot_shows_the_robot(browser):
    from PIL import Image

    def grab():
        return np.asarray(Image.open(io.BytesIO(browser.get_screenshot_as_png())).convert("RGB"), dtype=float)

    browser.execute_script(
        "window.viewer.animator.pause(); window.viewer.animator.seek(0.5); window.viewer.set_dirty();"
    )
    time.sleep(0.3)
    with_scene = grab()
    # The same view with Drake's geometry and the frames hidden: only the background and grid.
    browser.execute_script(
        """
        for (const name of ["drake", "opspace"]) { window.viewer.scene_tree.find([name]).object.visible = false; }
        window.viewer.set_dirty();
        """
    )
    time.sleep(0.3)
    background = grab()
    browser.execute_script(
        'for (const name of ["drake", "opspace"]) { window.viewer.scene_tree.find([name]).object.visible = true; }'
        " window.viewer.set_dirty();"
    )
    # Not blank: the picture varies (a blank page has no variance) ...
    assert with_scene.std() > 5.0
    # ... and the robot and the table cover a real part of it: at least 2 % of the pixels change
    # by more than 30 of 255 in some channel when they are hidden (the arm alone covers more).
    changed = np.max(np.abs(with_scene - background), axis=2) > 30.0
    assert changed.mean() > 0.02, changed.mean()


def test_runs_write_replay_html_beside_their_results(tmp_path):
    out = tmp_path / "run"
    run_scenario(load_scenario("puma_free_motion", ["duration=0.1"]), out)
    assert sorted(p.name for p in out.iterdir()) == ["log.npz", "metrics.json", "replay.html", "scenario.yaml"]
    assert not list(out.glob(".staging-*"))


def test_run_with_meshcat_prints_the_live_viewer_url(tmp_path, capsys):
    from opspace.diagrams import cli

    out = tmp_path / "live"
    code = cli.main(["run", "puma_free_motion", "--set", "duration=0.05", "--out", str(out), "--meshcat", "--quiet"])
    stdout = capsys.readouterr().out
    assert code == 0
    assert re.search(r"^meshcat: http://\S+:\d+", stdout, re.MULTILINE), stdout
    assert (out / "replay.html").is_file()
