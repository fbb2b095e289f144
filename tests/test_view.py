"""Plan viewer pages (toolkit.view): the documents, the self-contained page, and the page in a real browser.

The browser tests open each page from file:// in the system's headless Chromium through Playwright.
Without Chromium or Playwright they skip, saying which is missing; CI sets LOCOMO_REQUIRE_BROWSER=1,
and then a missing browser fails them instead.
"""

from __future__ import annotations

import json
import math
import os
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, FUZZ, ROOT
from conftest import cli_run as run
from toolkit.compile.compiler import compile_file
from toolkit.execution import Obstacle, simulate
from toolkit.navigation import ProcessOptions, load_level, path_on_level, segment_walkable
from toolkit.planning import plan_path
from toolkit.planning.explain import explain_path
from toolkit.view import (
    Role,
    crowd_document,
    evaluate_document,
    plan_document,
    render_page,
    role,
    scenario,
    simulation_document,
    write_page,
)
from toolkit.view import browser as chromium

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
COURTYARD = load_level(ROOT / "toolkit" / "levels" / "courtyard.obj")
OPTIONS = ProcessOptions.from_tables(SOLDIER)
PATH = path_on_level(COURTYARD, [2, 0, 2], [28, 0, 18], OPTIONS).path
PLAN = plan_path(SOLDIER, PATH.points, PATH.flags)
OBSTACLES = [Obstacle(10.0, 3.8, 0.5), Obstacle(22.0, 9.0, 0.4)]


def _walkable(p, q):  # type: ignore[no-untyped-def]
    return segment_walkable(COURTYARD, p, q)


SIM = simulate(SOLDIER, PLAN, PATH.points, PATH.flags, obstacles=OBSTACLES, walkable=_walkable)


def _plan_doc():  # type: ignore[no-untyped-def]
    return plan_document(SOLDIER, COURTYARD, PATH.points, PATH.flags, PATH.corridor, PLAN, "soldier plan",
                         funnel=PATH.raw_points)


def _sim_doc():  # type: ignore[no-untyped-def]
    return simulation_document(SOLDIER, COURTYARD, PATH.points, PATH.flags, PATH.corridor, PLAN, SIM,
                               "soldier simulation", obstacles=OBSTACLES)


# -- roles ------------------------------------------------------------------------------------------

def test_roles_tell_stops_turns_takeoffs_and_landings_apart_on_the_courtyard_plan():
    roles = {a.clip: role(a, SOLDIER) for a in PLAN.actions}
    assert roles == {"stand_start_run_f": Role.START, "run_loop": Role.GAIT, "run_turn_l45_lf": Role.TURN,
                     "run_jump_takeoff": Role.TAKEOFF, "jump_over_low": Role.TRAVERSAL,
                     "jump_land_run": Role.LANDING, "run_stop_l": Role.STOP}


# -- documents --------------------------------------------------------------------------------------

def test_plan_document_lays_the_actions_end_to_end_and_places_the_character_on_them():
    doc = _plan_doc()
    tl = doc["timeline"]
    acts = tl["actions"]
    assert [a["clip"] for a in acts] == [a.clip for a in PLAN.actions]
    assert acts[0]["t0"] == 0.0
    for a, b in zip(acts, acts[1:], strict=False):
        assert b["t0"] == a["t1"]
    assert tl["duration"] == pytest.approx(PLAN.duration, abs=1e-3)
    frames = tl["frames"]
    n = len(frames["t"])
    assert all(len(frames[k]) == n for k in ("x", "y", "heading", "speed_scale", "playback_rate", "action"))
    assert frames["left"] == [] and frames["right"] == []  # a plan has no per-frame feet
    assert (frames["x"][0], frames["y"][0]) == (2.0, 2.0)
    assert (frames["x"][-1], frames["y"][-1]) == (28.0, 18.0)
    # posttransfers start on their foot, the start leaves on its foot
    assert {(m["foot"], m["t"]) for m in tl["foot_marks"]} >= {("left", acts[0]["t1"]), ("left", acts[-1]["t0"])}
    run_loop = acts[1]
    assert run_loop["limits"] == {"gait": "run", "speed_scale": [0.85, 1.15], "playback_rate": [0.9, 1.1],
                                  "rate_change_per_s": 0.6}
    assert acts[0]["limits"]["gait"] == "run" and acts[0]["warp"] is None
    seg = tl["segments"][0]
    assert seg["goal"] == "turn" and seg["actions"] == [0, 1, 2]
    assert seg["choice"] == {"cost": seg["cost"], "terms": None, "runner_up": None}


def test_simulation_document_gives_every_frame_to_the_action_that_played_it_despite_the_evasive_clip():
    owner = [f.action for f in SIM.frames]  # as the executor stamped them
    assert _sim_doc()["timeline"]["frames"]["action"] == owner
    assert len(owner) == len(SIM.frames)
    for f, k in zip(SIM.frames, owner, strict=True):
        assert k >= 0 and (SIM.actions[k].clip, SIM.actions[k].kind) == (f.clip, f.kind)
    # the evasive stop is listed before the transfer it cut short, but its frames come after
    evasive = next(k for k, a in enumerate(SIM.actions) if a.note == "evasive")
    assert SIM.actions[evasive + 1].kind == "transfer"
    assert owner.index(evasive + 1) < owner.index(evasive)
    doc = _sim_doc()
    tl = doc["timeline"]
    assert [e["event"] for e in tl["events"]] == ["obstacle_hit", "replan", "obstacle_hit", "replan"]
    assert tl["obstacles"] == [[10.0, 3.8, 0.5], [22.0, 9.0, 0.4]]
    assert doc["summary"]["replans"] == 2
    assert len(tl["frames"]["left"]) == len(SIM.frames)
    gens = [s["generation"] for s in tl["segments"]]
    assert gens == sorted(gens) and gens[-1] == 2
    assert all(s["choice"] is None for s in tl["segments"] if s["generation"])
    assert doc["path"]["replanned"] != []


def test_frames_after_a_replans_start_belong_to_its_transfer_not_to_a_corner_transfer_that_played_no_frame():
    """The civilian hits an obstacle on its first leg and re-plans; the old plan's 0.16 m transfer past
    a corner plays no frame, and the re-plan's transfer after its start plays 87 (at 30 fps). The view
    once re-derived frame -> action and gave those 87 frames to the old transfer of the same clip."""
    from toolkit.execution import Executor

    civilian = compile_file(ANIMSETS / "civilian.yaml").tables
    points = [(0.0, 0.0), (0.0, 3.0), (0.0, 15.0), (-0.7071, 15.7071), (-1.4142, 15.0), (2.8284, 10.7574)]
    plan = plan_path(civilian, points, [frozenset()] * len(points))
    sim = Executor(civilian, dt=1 / 30).run(plan, points, obstacles=[Obstacle(0.0, 2.3753, 0.4)])
    owner = [f.action for f in sim.frames]
    assert [e["event"] for e in sim.events] == ["obstacle_hit", "replan"]
    start = next(k for k, a in enumerate(sim.actions) if a.clip == "civ_start_walk_b180")
    after = [i for i, k in enumerate(owner) if k == start + 1]
    assert sim.actions[start + 1].kind == "transfer" and len(after) == 87
    assert all(sim.frames[i].clip == "civ_walk_loop" for i in after)
    stamped = set(owner)
    assert all(k in stamped for k, a in enumerate(sim.actions) if a.duration > 0.2)


def test_a_clip_warped_onto_its_start_shows_the_warp_measured_from_the_frames():
    # start the character 0.3 m off: the first clip blends that out
    from toolkit.execution import Executor

    sim = Executor(SOLDIER).run(PLAN, PATH.points, PATH.flags, start=(2.0, 2.3))
    doc = simulation_document(SOLDIER, COURTYARD, PATH.points, PATH.flags, PATH.corridor, PLAN, sim, "off start",
                              start=(2.0, 2.3))
    first = doc["timeline"]["actions"][0]
    assert first["warp"] == {"m": 0.3, "deg": 0.0}


@settings(max_examples=8 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(1.0, 29.0), y=st.floats(0.5, 5.5), ox=st.floats(4.0, 18.0), r=st.floats(0.3, 0.8))
def test_every_simulated_frame_belongs_to_an_action_of_its_clip_for_random_goals_and_obstacles(x, y, ox, r):
    path = path_on_level(COURTYARD, [2, 0, 2], [x, 0, y + 14.0], OPTIONS).path
    plan = plan_path(SOLDIER, path.points, path.flags)
    oy = 2.0 + (ox - 2.0) * 0.2
    sim = simulate(SOLDIER, plan, path.points, path.flags, obstacles=[Obstacle(ox, oy, r)], walkable=_walkable)
    owner = [f.action for f in sim.frames]
    for f, k in zip(sim.frames, owner, strict=True):
        assert k >= 0 and (sim.actions[k].clip, sim.actions[k].kind) == (f.clip, f.kind)
    doc = simulation_document(SOLDIER, COURTYARD, path.points, path.flags, path.corridor, plan, sim, "random")
    for a in doc["timeline"]["actions"]:
        assert a["t1"] >= a["t0"]
    json.dumps(doc, allow_nan=False)


def test_crowd_document_thins_tracks_to_its_size_budget_and_keeps_the_last_frame():
    positions = [[(float(f), float(k)) for k in range(3)] for f in range(10)]
    doc = crowd_document(COURTYARD, positions, [0.5] * 10, {"agents": 3}, "crowd", budget_ms=1.0)
    cr = doc["crowd"]
    assert cr["stride"] == 1 and cr["kept"] == list(range(10))
    assert cr["agents"][2]["track"][:4] == [0.0, 2.0, 1.0, 2.0]
    assert cr["agents"][1]["distance_m"] == 9.0 and cr["agents"][1]["end"] == [9.0, 1.0]
    import toolkit.view.document as document

    old = document.MAX_CROWD_POINTS
    document.MAX_CROWD_POINTS = 12
    try:
        thin = crowd_document(COURTYARD, positions, [0.5] * 10, {}, "crowd")["crowd"]
    finally:
        document.MAX_CROWD_POINTS = old
    assert thin["stride"] == 3 and thin["kept"] == [0, 3, 6, 9]
    assert len(thin["agents"][0]["track"]) == 8


def test_a_scenario_opens_only_a_plan_or_a_simulation():
    with pytest.raises(ValueError, match="opens a plan or simulation document, not 'crowd'"):
        scenario("x", {}, {"kind": "crowd"})


# -- the page ---------------------------------------------------------------------------------------

def test_the_page_is_self_contained_and_its_data_cannot_end_the_script_early():
    doc = _plan_doc()
    doc["title"] = "</script><script>alert(1)</script> & co"
    text = render_page(doc)
    assert text.count("</script>") == 2  # the data's and the viewer's, nothing from the title
    assert "<title>&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt; &amp; co — locomo</title>" in text
    # nothing fetched: no src/href other than an inline icon, no address but the SVG namespace
    assert re.findall(r"\b(?:src|href)=\"([^\"]*)\"", text) == ["data:,"]
    assert set(re.findall(r"https?://[^\s\"')]+", text)) == {"http://www.w3.org/2000/svg"}
    data = re.search(r'<script id="locomo-data" type="application/json">(.*?)</script>', text, re.S)
    assert data is not None and json.loads(data.group(1))["title"] == doc["title"]


def test_render_page_refuses_documents_it_cannot_draw():
    with pytest.raises(ValueError, match="version 7"):
        render_page({"version": 7, "kind": "plan"})
    with pytest.raises(ValueError, match="kind 'graph' is not"):
        render_page({"version": 1, "kind": "graph"})


def test_cli_plan_simulate_and_crowd_write_pages(tmp_path):
    result = run("plan", "--html", str(tmp_path / "p.html"))
    assert result.exit_code == 0, result.output
    assert re.search(r"wrote .*p\.html \(0\.\d\d MB\)", result.stderr)
    assert (tmp_path / "p.html").read_text().startswith("<!DOCTYPE html>")
    result = run("simulate", "--obstacle", "10,3.8,0.5", "--html", str(tmp_path / "s.html"), "-f", "json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["metrics"]["replans"] == 1
    page = (tmp_path / "s.html").read_text()
    assert '"kind":"simulation"' in page and '"event":"obstacle_hit"' in page
    result = run("crowd", "--level", str(ROOT / "toolkit" / "levels" / "courtyard.obj"), "--agents", "4",
                 "--frames", "60", "--budget-units", "4", "--html", str(tmp_path / "c.html"))
    assert result.exit_code == 0, result.output
    assert '"kind":"crowd"' in (tmp_path / "c.html").read_text()


def test_cli_html_into_a_missing_folder_is_a_usage_error(tmp_path):
    result = run("plan", "--html", str(tmp_path / "nope" / "p.html"))
    assert result.exit_code == 2
    assert f"{tmp_path / 'nope' / 'p.html'}: folder {tmp_path / 'nope'} does not exist" in result.stderr


# -- in a real browser ------------------------------------------------------------------------------

MISSING = chromium.missing()
if MISSING and os.environ.get("LOCOMO_REQUIRE_BROWSER") == "1":
    raise RuntimeError(f"LOCOMO_REQUIRE_BROWSER=1 but {MISSING}")
needs_browser = pytest.mark.skipif(MISSING is not None, reason=f"browser tests need Chromium: {MISSING}")


@pytest.fixture(scope="module")
def context():  # type: ignore[no-untyped-def]
    with chromium.browser() as ctx:
        yield ctx


class Opened:
    def __init__(self, page, problems, requests):  # type: ignore[no-untyped-def]
        self.page, self.problems, self.requests = page, problems, requests


@pytest.fixture()
def open_page(context, tmp_path):  # type: ignore[no-untyped-def]
    pages = []

    def opener(doc, name="page.html"):  # type: ignore[no-untyped-def]
        path = tmp_path / name
        write_page(path, doc)
        page = context.new_page()
        problems: list[str] = []
        requests: list[str] = []
        page.on("console", lambda m: problems.append(f"{m.type}: {m.text}") if m.type in ("error", "warning")
                else None)
        page.on("pageerror", lambda e: problems.append(f"pageerror: {e}"))
        page.on("request", lambda r: requests.append(r.url))
        page.goto(path.as_uri())
        page.wait_for_selector("body[data-ready='1']", timeout=10_000)
        pages.append(page)
        return Opened(page, problems, requests)

    yield opener
    for page in pages:
        page.close()


def _character(page):  # type: ignore[no-untyped-def]
    return page.evaluate("() => window.locomoView.character()")


@needs_browser
def test_browser_plan_page_loads_clean_names_the_clips_and_scrubbing_moves_the_character(open_page, tmp_path):
    opened = open_page(_plan_doc())
    page = opened.page
    assert opened.problems == []
    assert opened.requests == [(tmp_path / "page.html").as_uri()]  # nothing fetched but the page
    names = page.eval_on_selector_all("#timeline .clip", "nodes => nodes.map(n => n.dataset.clip)")
    assert names == [a.clip for a in PLAN.actions]
    shown = page.text_content("#timeline")
    for clip in ("stand_start_run_f", "run_loop", "run_turn_l45_lf", "run_stop_l"):
        assert clip in shown
    assert _character(page) == {"x": 2, "y": 2}
    # the scrub bar, by keyboard: to the end is the goal
    page.focus("#scrub")
    page.keyboard.press("End")
    assert _character(page) == {"x": 28, "y": 18}
    assert page.inner_text("#time") == "10.12 / 10.12 s"
    # dragging on the timeline: half way is somewhere on the long run
    box = page.locator("#timeline").bounding_box()
    assert box is not None
    y = box["y"] + 120
    page.mouse.move(box["x"] + 100, y)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.3, y)
    page.mouse.up()
    here = _character(page)
    assert 5 < here["x"] < 19 and here["y"] < 6
    assert "run_loop (gait, segment 0)" in page.inner_text("#readout")
    # the readout names the axes from the document's names, not from the labels meant for people
    assert re.search(r" · x \d+(\.\d+)?, z \d+(\.\d+)? · heading ", page.inner_text("#readout"))
    assert opened.problems == []


@needs_browser
def test_browser_clicking_a_clip_shows_its_fields_and_says_a_page_without_explanations_has_no_terms(open_page):
    page = open_page(_plan_doc()).page
    page.click("#timeline .clip[data-clip='run_turn_l45_lf']")
    assert page.inner_text("#details-title").lower() == "clip 2: run_turn_l45_lf"
    details = page.inner_text("#details")
    assert "posttransfer" in details and "turn" in details and "left" in details
    assert "segment 0 ends in: turn" in details
    assert "built without the planner's explanations" in details
    assert page.eval_on_selector("#map .action.selected", "n => n.dataset.index") == "2"


def _explained_doc():  # type: ignore[no-untyped-def]
    plan, why = explain_path(SOLDIER, PATH.points, PATH.flags)
    return plan_document(SOLDIER, COURTYARD, PATH.points, PATH.flags, PATH.corridor, plan, "soldier plan",
                         funnel=PATH.raw_points, explanations=why), why


def test_plan_document_choice_is_the_explanation_its_terms_summing_to_the_segment_cost():
    doc, why = _explained_doc()
    segs = doc["timeline"]["segments"]
    assert [s["choice"]["option"] for s in segs] == [e.chosen.label for e in why]
    first = segs[0]["choice"]
    assert first["option"] == "turn run_turn_l45_lf in run (from stand_start_run_f)"
    assert first["runner_up"]["option"] == "turn run_cut_l45_lf in run (from stand_start_run_f)"  # the sharp 45
    for s in segs:
        ch = s["choice"]
        assert ch["cost"] == s["cost"]
        assert math.isclose(sum(ch["terms"].values()), ch["cost"], abs_tol=5e-4 * len(ch["terms"]))
    assert segs[1]["choice"]["runner_up"]["terms"]["stop where the path goes on"] == 4.0
    # before the jump, beside the take-off, only the quick stop fits (warped 17% shorter)
    assert segs[2]["choice"]["runner_up"]["end_clip"] == "run_stop_quick_l"
    assert ("stop run_stop_l: needs 1.68 m before the end point (warped as far as it may be), 1.50 m left"
            in segs[2]["choice"]["not_offered"])


@needs_browser
def test_browser_clicking_a_clip_shows_why_it_won_term_by_term_against_the_runner_up(open_page):
    doc, why = _explained_doc()
    opened = open_page(doc)
    page = opened.page
    page.click("#timeline .clip[data-clip='run_turn_l45_lf']")
    text = page.inner_text("#details .why")
    # (16: the walk start's walk_turn_l45 and the soldier's four sharp 45s among them)
    assert "chosen: turn run_turn_l45_lf in run (from stand_start_run_f) (16 options weighed)" in text
    assert "runner-up: turn run_cut_l45_lf in run (from stand_start_run_f)" in text  # the sharp 45, same foot
    assert "best other ending" not in text  # the runner-up is it
    rows = page.eval_on_selector_all("#details .why table.terms tr[data-term]",
                                     "rs => rs.map(r => [...r.cells].map(c => c.textContent))")
    chosen, runner = why[0].chosen, why[0].runner_up
    assert runner is not None
    expect = {t.term.value: t.value for t in chosen.terms + chosen.lookahead}
    assert {r[0]: r[1] for r in rows if r[1] != "–"} == {k: f"{round(v, 3):g}" for k, v in expect.items()}
    assert runner.end_clip == "run_cut_l45_lf" and runner.rank > chosen.rank
    assert page.get_attribute("#details .why tr[data-term='turn warp'] td", "title") == \
        f"TURN_WARP_COST_PER_DEG x {abs(PLAN.actions[2].turn_warp_deg):.3g}"
    page.click("#timeline .clip[data-clip='run_stop_l']")
    assert "runner-up: stop run_stop_quick_l in run" in page.inner_text("#details .why")  # (the same foot)
    assert opened.problems == []


@needs_browser
def test_browser_segment_labels_stay_inside_their_segment(open_page):
    page = open_page(_explained_doc()[0]).page
    boxes = page.evaluate("""() => [...document.querySelectorAll('#timeline .segment-label')].map(t => {
        const r = t.getBBox(), rect = t.previousSibling.getBBox();
        return [t.textContent, r.x + r.width, rect.x + rect.width]; })""")
    assert [b[0] for b in boxes][:2] == ["segment 0 · turn", "segment 1 · pass"]
    assert any(b[0].endswith("…") for b in boxes)  # segment 2 (the take-off) is too short for its label
    assert all(right <= end + 0.5 for _name, right, end in boxes)


@needs_browser
def test_browser_play_advances_and_pause_stops(open_page):
    page = open_page(_sim_doc()).page
    page.click("#play")
    page.wait_for_function("() => Number(document.getElementById('scrub').value) > 10", timeout=5000)
    page.click("#play")
    frame = page.eval_on_selector("#scrub", "n => Number(n.value)")
    page.wait_for_timeout(200)
    assert page.eval_on_selector("#scrub", "n => Number(n.value)") == frame
    page.click("#step-fwd")
    assert page.eval_on_selector("#scrub", "n => Number(n.value)") == frame + 1


@needs_browser
def test_browser_simulation_page_shows_events_obstacles_and_feet(open_page):
    opened = open_page(_sim_doc())
    page = opened.page
    assert opened.problems == []
    labels = page.eval_on_selector_all("#timeline [data-lane='events'] text",
                                       "nodes => nodes.map(n => n.firstChild.nodeValue)")
    assert labels == ["events", "obstacle hit", "replan", "obstacle hit", "replan"]
    # (10 plants: after the second re-plan a dash and three steps, where a walk started and stopped before)
    assert page.locator("#timeline [data-lane='left foot'] rect").count() >= 10
    page.click("#timeline .clip[data-clip='run_stop_quick_l'] >> nth=0")  # (the evasive stop: the shortest)
    assert "played outside the plan" in page.inner_text("#details")


def _event_names(page):  # type: ignore[no-untyped-def]
    return page.eval_on_selector_all(
        "#timeline [data-lane='events'] text.event-name",
        "nodes => nodes.map(n => { const b = n.getBBox(); "
        "return [n.firstChild.nodeValue, b.x, b.y, b.width, b.height]; })")


def _overlapping(boxes):  # type: ignore[no-untyped-def]
    return [(a[0], b[0]) for i, a in enumerate(boxes) for b in boxes[i + 1:]
            if a[1] < b[1] + b[3] and b[1] < a[1] + a[3] and a[2] < b[2] + b[4] and b[2] < a[2] + a[4]]


@needs_browser
def test_browser_event_names_never_overprint_each_other(open_page):
    # the obstacles the review found overprinting: a hit, a re-plan and four fail-safes within 3 s
    obstacles = [Obstacle(12.0, 3.8, 0.6), Obstacle(22.0, 9.0, 0.5)]
    sim = simulate(SOLDIER, PLAN, PATH.points, PATH.flags, obstacles=obstacles, walkable=_walkable)
    doc = simulation_document(SOLDIER, COURTYARD, PATH.points, PATH.flags, PATH.corridor, PLAN, sim, "crowded",
                              obstacles=obstacles)
    assert len(doc["timeline"]["events"]) == 4  # 8 before the soldier's issue-17 clips (four fail-safes gone)
    page = open_page(doc).page
    names = _event_names(page)
    assert [n[0] for n in names] == [e["event"].replace("_", " ") for e in doc["timeline"]["events"]]
    assert _overlapping(names) == []
    assert page.locator("#timeline .event-hidden").count() == 0
    # the planner's step stretch, in the corrections lane (since the soldier's issue-17 clips, one
    # diagonal double step where three fail-safe steps of x0.774 were played; since the stop warp and
    # the soldier's three-step diagonals, three steps where a walk started and stopped, and stops
    # played 13.2% and 6.7% longer so that their entry foot lands at speed scale 1; since the planner
    # takes the phase after a passed corner with the speed-scale ramp, the re-planned walk stop 15.8% shorter;
    # since the soldier's walking turns, the walk's best way on that 2.55 m leg is walk_turn_r45, which costs
    # more than a dash: a dash and three steps where the walk started and stopped; since the run after a
    # turning clip steers what the clip leaves of the corner, the re-plan starts a few millimetres away:
    # the three steps x1.018, the dash x0.912)
    marks = page.eval_on_selector_all("#timeline [data-lane='corrections'] rect title",
                                      "nodes => nodes.map(n => n.textContent)")
    assert [m for m in marks if "stretch" in m] == ["stand_two_steps_fl45: stretch ×1.166",
                                                    "stand_three_steps_fr45: stretch ×1.018",
                                                    "stand_dash_fl45: stretch ×0.912",
                                                    "stand_three_steps_f: stretch ×0.833",
                                                    "run_stop_l: stretch ×1.067"]
    # twelve events in 0.2 s: four rows of names, the rest counted under the lane's name, none overprinted
    doc["timeline"]["events"] = [{"t": 5.0 + 0.02 * k, "event": "replan", "text": f"replan {k}"} for k in range(12)]
    page = open_page(doc, "dense.html").page
    names = _event_names(page)
    assert len(names) == 4 and _overlapping(names) == []
    assert page.eval_on_selector("#timeline .event-hidden", "n => n.firstChild.nodeValue") == "+8 unnamed"
    assert page.locator("#timeline [data-lane='events'] line.event-line").count() == 12


@needs_browser
def test_browser_crowd_page_lists_agents_and_scrubbing_moves_them(open_page):
    positions = [[(2.0 + 0.1 * f, 2.0 + k) for k in range(3)] for f in range(120)]
    opened = open_page(crowd_document(COURTYARD, positions, [0.2] * 119 + [3.0], {"agents": 3}, "crowd",
                                      budget_ms=1.0))
    page = opened.page
    assert opened.problems == []
    assert page.locator("#agents tr[data-agent]").count() == 3
    assert page.evaluate("() => window.locomoView.agent(1)") == {"x": 2, "y": -3}  # y is drawn upwards
    page.focus("#scrub")
    page.keyboard.press("End")
    assert page.evaluate("() => window.locomoView.agent(1)") == {"x": 13.9, "y": -3}
    assert "1 frames over" in page.text_content("#timeline")
    page.click("#agents tr[data-agent='2']")
    assert page.inner_text("#details-title").lower() == "agent 2"


@needs_browser
def test_browser_evaluate_page_opens_each_scenario(open_page):
    doc = evaluate_document([scenario("obstacles", {"replans": 2}, _sim_doc()),
                             scenario("plain plan", {"replans": 0}, _plan_doc())], "evaluate")
    opened = open_page(doc)
    page = opened.page
    assert page.locator(".scenario").count() == 2
    assert page.inner_text("#title") == "evaluate — obstacles"
    page.click(".scenario[data-scenario='1']")
    assert page.inner_text("#title") == "evaluate — plain plan"
    names = page.eval_on_selector_all("#timeline .clip", "nodes => nodes.map(n => n.dataset.clip)")
    assert names == [a.clip for a in PLAN.actions]
    page.focus("#scrub")
    page.keyboard.press("End")
    assert _character(page) == {"x": 28, "y": 18}
    assert opened.problems == []


def test_browser_missing_reason_names_what_is_missing(monkeypatch):
    monkeypatch.setenv("LOCOMO_CHROMIUM", "/nonexistent/chromium")
    assert chromium.missing() == "no system Chromium (apt-get install chromium, or set LOCOMO_CHROMIUM)"


def test_pictures_and_pages_frame_a_level_one_way():
    import matplotlib

    matplotlib.use("Agg")
    from toolkit.navigation.loaders import _corridor_around
    from toolkit.navigation.plot import POLYLINE_MARGIN, frame_bounds, ground_axes, new_figure

    line = _corridor_around([(0.0, 0.0), (40.0, 10.0)], "line")  # what a polyline without a corridor gets
    focus = [(5.0, 1.0), (20.0, 6.0)]
    assert frame_bounds(line, focus) == (5.0 - POLYLINE_MARGIN, 1.0 - POLYLINE_MARGIN, 20.0 + POLYLINE_MARGIN,
                                         6.0 + POLYLINE_MARGIN)
    assert frame_bounds(COURTYARD, focus) == COURTYARD.plan_bounds()
    assert frame_bounds(None, ()) == (-POLYLINE_MARGIN, -POLYLINE_MARGIN, POLYLINE_MARGIN, POLYLINE_MARGIN)
    doc = plan_document(SOLDIER, line, focus, [frozenset()] * 2, [], plan_path(SOLDIER, focus), "line")
    assert doc["level"]["bounds"] == [2.0, -2.0, 23.0, 9.0]
    assert doc["level"]["axis_names"] == ["x", "y"] and ground_axes(COURTYARD) == ("x", "z")
    fig, ax = new_figure(line, "line", focus=focus)
    span = 23.0 - 2.0  # the picture adds 2% of the longer side around the frame
    assert ax.get_xlim() == pytest.approx((2.0 - 0.02 * span, 23.0 + 0.02 * span))
    assert ax.get_ylabel() == "y (m)"


def test_a_scenario_page_needs_no_level_and_frames_its_paths():
    doc = simulation_document(SOLDIER, None, PATH.points, PATH.flags, [], PLAN, SIM, "no level")
    assert doc["level"]["polygons"] == [] and doc["level"]["corridor"] == []
    xs = [p[0] for p in doc["path"]["planned"]] + doc["timeline"]["frames"]["x"]
    assert doc["level"]["bounds"][0] == round(min(xs) - 3.0, 3)
    page = render_page(evaluate_document([scenario("no level s", {}, doc)], "evaluate"))
    assert '"name":"no level s"' in page and '"polygons":[]' in page


# -- pictures ---------------------------------------------------------------------------------------

def _svg_texts(path):  # type: ignore[no-untyped-def]
    import html as _html

    return [_html.unescape(t) for t in re.findall(r"<text[^>]*>([^<]*)</text>", path.read_text())]


def test_plan_picture_names_every_clip_and_keys_stops_and_turns_apart_from_the_path(tmp_path):
    from toolkit.view.palette import COLOURS, PLANNED
    from toolkit.view.plots import plot_plan

    out = tmp_path / "plan.svg"
    plot_plan(COURTYARD, SOLDIER, PATH.raw_points, PATH.points, PATH.corridor, PLAN, out, "plan")
    texts = _svg_texts(out)
    for a in PLAN.actions:
        assert a.clip in texts
    for entry in ("clip: stop", "clip: turn", "clip: gait", "planned path", "not walkable", "walkable",
                  "corridor (polygons on the path)", "flagged area"):
        assert entry in texts
    # the colours of the strokes drawn are the roles' (gait is the commonest: it must be in the picture)
    strokes = set(re.findall(r"stroke: ?(#[0-9a-f]{6})", out.read_text()))
    assert {COLOURS[Role.STOP], COLOURS[Role.TURN], COLOURS[Role.GAIT], COLOURS[Role.START], PLANNED} <= strokes


def _lab(colour: str) -> tuple[float, float, float]:
    """CIE L*a*b* (D65) of an sRGB ``#rrggbb``."""
    rgb = [int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    r, g, b = (c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb)
    xyz = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047, 0.2126 * r + 0.7152 * g + 0.0722 * b, \
        (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883
    fx, fy, fz = (t ** (1 / 3) if t > 0.008856 else 7.787 * t + 16 / 116 for t in xyz)
    return 116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)


MIN_DELTA_E = 12.0
"""Colours drawn on one map differ by at least this CIE76 distance (2.3 is just noticeable side by side;
a thin stroke on a fill needs far more)."""


def test_every_colour_drawn_on_a_map_is_far_from_every_other():
    from toolkit.view import palette as P

    # everything a plan or simulation map draws, in the pictures and on the page: the level, the paths,
    # obstacles and every clip role (the start and goal markers reuse the start and stop clips' colours,
    # on purpose: the same meaning, and a marker's shape tells them from a stroke)
    shared = {"walkable": P.WALKABLE, "corridor": P.CORRIDOR, "not walkable": P.BLOCKED, "flagged": P.FLAGGED,
              "centre's limit": P.LIMIT,
              "funnel": P.FUNNEL, "planned": P.PLANNED, "executed": P.EXECUTED, "obstacle": P.OBSTACLE,
              **{f"clip: {r}": c for r, c in P.COLOURS.items()}}
    assert len(P.COLOURS) == len(Role)
    assert (P.START, P.GOAL) == (P.COLOURS[Role.START], P.COLOURS[Role.STOP])
    near = [(a, b, round(math.dist(_lab(x), _lab(y)), 1)) for i, (a, x) in enumerate(shared.items())
            for b, y in list(shared.items())[i + 1:] if math.dist(_lab(x), _lab(y)) < MIN_DELTA_E]
    assert near == []


def test_simulation_picture_shows_the_largest_deviation_and_labels_events(tmp_path):
    from toolkit.view.plots import plot_simulation

    plain = simulate(SOLDIER, PLAN, PATH.points, PATH.flags)
    out = tmp_path / "sim.svg"
    plot_simulation(COURTYARD, SOLDIER, PATH.raw_points, PATH.points, PATH.corridor, plain, [], out, "sim")
    texts = _svg_texts(out)
    assert f"largest deviation {plain.metrics['max_lateral_deviation_m']:.2f} m (zoom)" in texts
    assert "largest deviation 0.17 m (zoom)" in texts
    assert "executed root path" in texts and "planned path" in texts
    out = tmp_path / "obstacles.svg"
    plot_simulation(COURTYARD, SOLDIER, PATH.raw_points, PATH.points, PATH.corridor, SIM, OBSTACLES, out, "sim")
    texts = _svg_texts(out)
    assert [t for t in texts if t.startswith(("obstacle hit ", "replan "))] == [
        "obstacle hit 2.3 s", "replan 3.5 s", "obstacle hit 9.4 s", "replan 10.6 s"]  # (the evasive stop the quick one:
    # 1.2 s where the skid took 0.8; 8.9, 9.7 before it, 8.7, 9.4 before both-foot turns)


def test_plan_and_simulation_pictures_draw_the_level_as_loaded_and_the_disc_nearest_a_wall(tmp_path):
    """The floor plan is the map itself, not the search's shrunk copy (whose margin made a root 0.74 m from
    the wall's corner look like it walked into it), with the centre's limit dashed and the disc where the
    character comes nearest a wall, its room said as the judge measures it."""
    import csv

    import numpy as np

    from toolkit.quality.clearance import LevelArea

    data = ROOT / "tests" / "data" / "levels"
    out = tmp_path / "a.svg"
    result = run("simulate", "sentry", "--level", str(data / "arena.map"), "--from", "5,5", "--to", "40,40",
                 "--plot", str(out))
    assert result.exit_code == 0, result.output
    texts = _svg_texts(out)
    assert "centre's limit (0.3 m from walls)" in texts
    assert "nearest a wall: 0.44 m clear (disc 0.3 m)" in texts
    assert run("plan", "sentry", "--level", str(data / "arena.map"), "--from", "5,5", "--to", "40,40",
               "--plot", str(tmp_path / "p.svg")).exit_code == 0
    assert "centre's limit (0.3 m from walls)" in _svg_texts(tmp_path / "p.svg")
    # a navmesh has no disc (Recast eroded it): the root against the mesh, the figure the judge's
    out = tmp_path / "n.svg"
    sim = run("simulate", "--level", str(data / "nav_test.navmesh.obj"), "--from", "13,-2.27,-16.3",
              "--to", "1.7,-2.27,22", "--plot", str(out), "--trace", str(tmp_path / "t.csv"))
    assert sim.exit_code == 0, sim.output
    rows = list(csv.DictReader((tmp_path / "t.csv").open()))
    xy = np.array([(float(r["x"]), float(r["y"])) for r in rows])
    reach = float(LevelArea(load_level(data / "nav_test.navmesh.obj")).penetration(xy, 0.0).max())
    # (the corner is moved off the eroded boundary now: the nearest is the goal, on the boundary, which
    # the trace's 0.1 mm rounding may put a hair outside)
    words = f"cuts a wall by {reach:.2f} m" if reach > 1e-4 else f"{0.0 - min(reach, 0.0):.2f} m clear"
    assert f"nearest a wall: {words} (root)" in _svg_texts(out)
    assert not any(t.startswith("centre's limit") for t in _svg_texts(out))
    # floors over floors: each frame against its path's own floor's walls, as the judge measures (the
    # walls of the floor above put it "0.00 m clear" where the judge measured 0.46)
    from toolkit.compile.compiler import load_or_compile
    from toolkit.navigation.plot import Floor
    from toolkit.routing import route
    from toolkit.view.plots import closest_to_a_wall

    mesh, ends = data / "nav_test.navmesh.obj", (["33.270", "-1.964", "10.684"], ["38.192", "4.536", "7.118"])
    out = tmp_path / "f.svg"
    sim = run("simulate", "--level", str(mesh), "--from", ",".join(ends[0]), "--to", ",".join(ends[1]),
              "--plot", str(out), "--trace", str(tmp_path / "f.csv"))
    assert sim.exit_code == 0, sim.output
    assert "nearest a wall: 0.46 m clear (root)" in _svg_texts(out)
    found, _ = route(load_or_compile("soldier"), mesh, [float(v) for v in ends[0]], [float(v) for v in ends[1]], None)
    xy = np.array([(float(r["x"]), float(r["y"])) for r in csv.DictReader((tmp_path / "f.csv").open())])
    near = closest_to_a_wall(Floor.of(found), xy)
    judged = LevelArea(found.source).on_floor(found.path).penetration(xy, 0.0).max()
    assert near is not None and near[1] == pytest.approx(float(judged), abs=1e-9)


def _arena_sentry_plan_doc():  # type: ignore[no-untyped-def]
    from toolkit.compile.compiler import load_or_compile
    from toolkit.navigation.plot import Floor
    from toolkit.routing import route
    from toolkit.view import plan_document

    sentry = load_or_compile("sentry")
    found, _ = route(sentry, ROOT / "tests" / "data" / "levels" / "arena.map", [5, 5], [40, 40], None)
    plan = plan_path(sentry, found.points, found.path.flags, room=found.room)
    return plan_document(sentry, Floor.of(found), found.points, found.path.flags, found.path.corridor, plan, "t")


@needs_browser
def test_browser_page_keys_the_centres_limit_and_draws_it_dashed(open_page):
    opened = open_page(_arena_sentry_plan_doc())
    assert opened.problems == []
    assert "centre's limit (0.3 m from walls)" in opened.page.text_content("#legend")
    assert opened.page.eval_on_selector_all("#map path[stroke-dasharray='4 3']", "n => n.length") == 1


def test_the_page_draws_the_level_as_loaded_the_corridor_searched_and_the_centres_limit():
    from toolkit.compile.compiler import load_or_compile
    from toolkit.navigation.clearance import clearance_level
    from toolkit.navigation.plot import Floor
    from toolkit.navigation.walls import walls
    from toolkit.routing import route
    from toolkit.view import plan_document

    sentry = load_or_compile("sentry")
    found, _ = route(sentry, ROOT / "tests" / "data" / "levels" / "arena.map", [5, 5], [40, 40], None)
    plan = plan_path(sentry, found.points, found.path.flags, room=found.room)
    lv = plan_document(sentry, Floor.of(found), found.points, found.path.flags, found.path.corridor, plan,
                       "t")["level"]
    loaded, searched = found.source, found.result.level
    assert loaded is not None and loaded is not searched
    assert len(lv["polygons"]) == len(loaded.polys) != len(searched.polys)
    assert len(lv["corridor_polygons"]) == len(set(found.path.corridor)) > 0
    assert lv["limit_radius"] == 0.3 and len(lv["limit"]) == len(walls(clearance_level(loaded, 0.3)))
    bare = plan_document(sentry, searched, found.points, found.path.flags, found.path.corridor, plan, "t")["level"]
    assert bare["limit"] == [] and bare["limit_radius"] == 0.0 and len(bare["polygons"]) == len(searched.polys)


def test_crowd_and_measure_pictures_have_their_keys(tmp_path):
    from toolkit.mocap.measure import measure
    from toolkit.view.plots import plot_crowd, plot_measure

    positions = [[(2.0 + 0.1 * f, 2.0 + k) for k in range(3)] for f in range(30)]
    plot_crowd(COURTYARD, positions, tmp_path / "c.svg", "crowd")
    texts = _svg_texts(tmp_path / "c.svg")
    assert {"track (3 agents, one colour each)", "start", "end (last frame)", "not walkable"} <= set(texts)
    bvh = ROOT / "tests" / "data" / "mocap" / "cmu_131_01.bvh"
    plot_measure([measure(bvh)], tmp_path / "m.svg")
    texts = _svg_texts(tmp_path / "m.svg")
    assert {"forward (m)", "right of the initial facing (m)", "left foot planted", "right foot planted",
            "time (s)", "ground speed (m/s)"} <= set(texts)
    # each clip's contact rows named on their own axis (not on negative speed ticks)
    assert {"cmu_131_01 L", "cmu_131_01 R"} <= set(texts)
    assert "foot planted (L blue, R orange), by clip" in texts
    # beyond tab20's 20 colours the key says they repeat; the page takes the picture's colours
    many = [[(2.0 + 0.1 * f, 1.0 + 0.5 * k) for k in range(25)] for f in range(3)]
    plot_crowd(COURTYARD, many, tmp_path / "c25.svg", "crowd")
    key = "track (25 agents; the 20 colours repeat: agents 20 apart share one)"
    assert key in _svg_texts(tmp_path / "c25.svg")
    doc = crowd_document(COURTYARD, many, [0.1] * 3, {}, "crowd")
    assert doc["crowd"]["track_key"] == key
    assert doc["crowd"]["agents"][20]["colour"] == doc["crowd"]["agents"][0]["colour"] != \
        doc["crowd"]["agents"][1]["colour"]


@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 30), st.floats(0, 20), st.integers(0, 3)), min_size=1, max_size=25))
def test_placed_labels_never_overlap(points):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from toolkit.navigation.plot import place_labels

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.set_xlim(0, 30)
    ax.set_ylim(0, 20)
    dropped = place_labels(ax, [(x, y, f"label_{i}", "#000000", p) for i, (x, y, p) in enumerate(points)])
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in ax.texts]
    plt.close(fig)
    assert len(boxes) + dropped == len(points)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)


@pytest.mark.parametrize("command", [["plan"], ["simulate"], ["crowd", "--level", "l.obj", "--agents", "1",
                                                               "--frames", "1", "--budget-ms", "1"]])
def test_cli_html_must_be_an_html_file_and_is_refused_before_any_work(command, tmp_path):
    result = run(*command, "--html", str(tmp_path / "page.svg"))
    assert result.exit_code == 2
    assert result.stdout == ""
    assert f"--html {tmp_path / 'page.svg'}: the page is HTML; give a file ending in .html" in result.stderr
    assert not (tmp_path / "page.svg").exists()


@needs_browser
def test_browser_corrections_lane_shows_the_planners_corrections_by_clip(open_page):
    from toolkit.planning.model import Plan

    acts = list(PLAN.actions)
    acts[0] = acts[0]._replace(start_correction_deg=-15.6)
    acts[2] = acts[2]._replace(turn_warp_deg=4.25)
    acts[-1] = acts[-1]._replace(step_stretch=1.0625)
    plan = Plan(acts, PLAN.segments, PLAN.final, PLAN.warnings)
    doc = plan_document(SOLDIER, COURTYARD, PATH.points, PATH.flags, PATH.corridor, plan, "corrected")
    opened = open_page(doc)
    page = opened.page
    titles = page.eval_on_selector_all("#timeline [data-lane='corrections'] rect title",
                                       "nodes => nodes.map(n => n.textContent)")
    assert titles == ["stand_start_run_f: start corr. -15.6°", "run_turn_l45_lf: turn warp 4.3°",
                      "run_stop_l: stretch ×1.063"]
    page.click("#timeline .clip[data-clip='run_turn_l45_lf']")
    assert "turn warp\t4.25°" in page.inner_text("#details")
    assert opened.problems == []


@needs_browser
def test_browser_timeline_zooms_in_time_and_seeks_inside_the_zoomed_window(open_page):
    page = open_page(_plan_doc()).page
    box = page.locator("#timeline").bounding_box()
    assert box is not None
    lanes_left, lanes_right = box["x"] + 92, box["x"] + box["width"] - 14
    middle = (lanes_left + lanes_right) / 2
    y = box["y"] + 120  # the speed-scale lane (a click on a clip would select it instead)
    page.mouse.move(middle, y)
    for _ in range(5):
        page.mouse.wheel(0, -100)  # zoom in around the middle, 1.25x per notch
    ticks = page.eval_on_selector_all("#timeline .axis text", "nodes => nodes.map(n => n.textContent)")
    assert ticks[0] != "0 s"  # the window no longer starts at 0
    page.mouse.click(lanes_left + 1, y)
    t = page.eval_on_selector("#scrub", "n => Number(n.value)") / 30.0
    span = 10.12 / 1.25 ** 5
    assert (10.12 - span) / 2 - 0.1 < t < (10.12 - span) / 2 + 0.2
    page.mouse.dblclick(middle, y)
    ticks = page.eval_on_selector_all("#timeline .axis text", "nodes => nodes.map(n => n.textContent)")
    assert ticks[0] == "0 s"
