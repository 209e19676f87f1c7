"""Campaign files: a scene, a space of edits of its keys, metrics and settings, in one form.

- string, boolean and numeric axes render end to end as a dataset: the index holds each
  configuration's values as set, and that configuration's own ``run.json`` holds them too;
- a base light may leave out the keys the axes set (``{kind: pwm, edge: rc}``);
- every configuration is checked in its own scene: an ``hlc`` the edge of that configuration
  refuses is reported with the configuration, one that the base's edge would refuse is not;
- built-in metrics may be listed by name;
- bad files give one line naming ``file:line`` (the axis value's line where one is at fault),
  the key, and exit status 2, before anything renders;
- ``schema --campaign`` and ``validate`` know campaigns.

The expected messages come from the models' own rules: a step edge takes ``hlc = 0``
(:mod:`flickervideo.light.pwm`), ``sensor.noise`` is true or false (``scene.spec``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from flickervideo.campaign import campaign_from_dict, load_campaign
from flickervideo.errors import SceneError
from tests._cli import run_cli

SOURCE = {"kind": "pwm", "frequency_hz": 145, "duty_cycle": 0.25, "offset": 0.25, "contrast": 0.5}
SCENE = {
    "name": "tiny",
    "seed": 1,
    "camera": {"width": 16, "height": 12, "fps": 30, "frames": 3, "exposure_ms": 5},
    "background": {"level": 0.05},
    "lights": [{"name": "led", "rect": [2, 2, 8, 8], "source": SOURCE}],
}
#: The same in physical units, for a sensor (whose section the axes' sensor keys add).
PHYSICAL = SCENE | {
    "background": {"level": 0.05, "luminance_cd_m2": 5},
    "lights": [{"name": "led", "rect": [2, 2, 8, 8], "luminance_cd_m2": 200, "source": SOURCE}],
}


def write(folder: Path, campaign: dict, name: str = "c.yaml") -> Path:
    file = folder / name
    file.write_text(yaml.safe_dump(campaign, sort_keys=False), encoding="utf-8")
    return file


def line_of(file: Path, text: str, after: str | None = None) -> int:
    """The first line (1-based) that starts with ``text`` (below the one with ``after``)."""
    lines = file.read_text(encoding="utf-8").splitlines()
    start = 0 if after is None else next(i for i, t in enumerate(lines) if after in t)
    return next(i for i, t in enumerate(lines[start:], start + 1) if t.lstrip().startswith(text))


def error_of(argv: list[str]) -> str:
    """The one line of a command that fails with status 2 and writes nothing on stdout."""
    rc, out, err = run_cli(argv)
    assert (rc, out) == (2, ""), (rc, out, err)
    assert err.count("\n") == 1 and err.startswith("flickervideo: error: "), err
    return err.removeprefix("flickervideo: error: ").rstrip("\n")


def test_string_boolean_and_numeric_axes_render_as_set(tmp_path):
    import pyarrow.parquet as pq

    campaign = {
        "name": "kinds",
        "scene": PHYSICAL,  # no sensor section: the axes' sensor keys add it
        "formats": ["exr"],
        "frames": 2,
        "metrics": ["fmi", "mmp"],  # built-ins by name: recorded once, as always
        "axes": {
            "lights[0].source.edge": ["step", "rc"],
            "sensor.cfa": ["RGGB", "RCCB"],
            "sensor.noise": [False],
            "camera.exposure_ms": [3],
        },
    }
    file = write(tmp_path, campaign)
    rc, _, err = run_cli(["dataset", str(file), "-o", str(tmp_path / "o"), "-q", "--workers", "1"])
    assert (rc, err) == (0, ""), err
    table = pq.read_table(tmp_path / "o" / "index").to_pylist()
    rows = {r["config_id"]: r for r in table if r["roi"] == "led"}
    expected = {  # C order: the last axis fastest
        0: ("step", "RGGB"), 1: ("step", "RCCB"), 2: ("rc", "RGGB"), 3: ("rc", "RCCB"),
    }  # fmt: skip
    assert sorted(rows) == [0, 1, 2, 3]
    for i, (edge, cfa) in expected.items():
        row = rows[i]
        assert row["lights[0].source.edge"] == edge and row["sensor.cfa"] == cfa
        assert row["sensor.noise"] is False and row["camera.exposure_ms"] == 3.0
        assert 0 <= row["fmi"] <= 1
        run = json.loads((tmp_path / "o" / row["path"] / "run.json").read_text(encoding="utf-8"))
        scene = run["scene"]
        assert scene["lights"][0]["source"]["edge"] == edge
        assert scene["sensor"]["cfa"] == cfa and scene["sensor"]["noise"] is False
        assert scene["camera"]["exposure_ms"] == 3.0 and scene["camera"]["frames"] == 2


def test_a_base_light_may_leave_out_the_keys_the_axes_set(tmp_path):
    scene = SCENE | {"lights": [{"name": "led", "rect": [2, 2, 8, 8],
                                 "source": {"kind": "pwm", "edge": "rc"}}]}  # fmt: skip
    axes = {
        "lights[name=led].source.frequency_hz": [100, 200],
        "lights[name=led].source.duty_cycle": [0.5],
    }
    plan = campaign_from_dict({"scene": scene, "axes": axes}, base=tmp_path)
    assert plan.n == 2
    sources = [plan.config_scene(i).light("led").source for i in range(2)]
    assert [(s.frequency_hz, s.duty_cycle, s.edge) for s in sources] == [
        (100.0, 0.5, "rc"),
        (200.0, 0.5, "rc"),
    ]


def test_the_schema_takes_what_the_loader_takes_and_keeps_its_branches():
    """An editor validating with ``schema --campaign`` must not flag a base light that leaves
    out what the axes set; a light's ``kind`` and exactly one shape still decide the branch."""
    import jsonschema

    from flickervideo.campaign import campaign_schema

    check = jsonschema.Draft202012Validator(campaign_schema())
    light = {"name": "led", "rect": [2, 2, 8, 8], "source": {"kind": "pwm", "edge": "rc"}}
    axes = {"lights[name=led].source.frequency_hz": [100, 200]}
    doc = {"scene": SCENE | {"lights": [light]}, "axes": axes}
    assert list(check.iter_errors(doc)) == []
    campaign_from_dict(doc | {"axes": axes | {"lights[name=led].source.duty_cycle": [0.5]}})
    for broken in (
        light | {"source": {"edge": "rc"}},  # no kind: no source branch
        light | {"circle": {"center": [4, 4], "radius": 2}},  # two shapes
    ):
        assert list(check.iter_errors(doc | {"scene": SCENE | {"lights": [broken]}})) != []
    assert list(check.iter_errors({"scene": doc["scene"]})) != []  # neither axes nor sample


def test_each_value_is_checked_in_its_own_configuration(tmp_path):
    # the base's edge (step) refuses hlc 0.001; configuration 0's (rc) takes it
    step = SCENE | {"lights": [{"name": "led", "rect": [2, 2, 8, 8],
                                "source": SOURCE | {"edge": "step"}}]}  # fmt: skip
    axes = {"lights[0].source.edge": ["rc"], "lights[0].source.hlc": [0.001]}
    assert campaign_from_dict({"scene": step, "axes": axes}, base=tmp_path).n == 1
    # swept over both edges: configuration 1 (step) refuses it, named with its values
    axes = {"lights[0].source.edge": ["rc", "step"], "lights[0].source.hlc": [0.001]}
    file = write(tmp_path, {"scene": step, "axes": axes})
    said = error_of(["validate", str(file)])
    line = line_of(file, "- 0.001")
    assert said.startswith(f"{file}:{line}: axes['lights[0].source.hlc']: 0.001 in configuration "
                           "1 (lights[0].source.edge='step', lights[0].source.hlc=0.001): "
                           "lights[0].source")  # fmt: skip
    assert "hlc must be 0 for edge 'step', got 0.001" in said


def test_metrics_are_listed_by_name(tmp_path):
    metrics = ["fmi", "fdi", "mmp", {"metric": "saturated", "higher_is": "worse"}]
    plan = campaign_from_dict(
        {"scene": SCENE, "metrics": metrics, "axes": {"seed": [1]}}, base=tmp_path
    )
    assert plan.metrics == ("fmi", "fdi", "mmp", "saturated")
    assert plan.render_metrics == ("saturated",)  # a render records FMI, FDI and MMP always


@pytest.mark.parametrize(
    ("edit", "at", "said"),
    [
        (  # a key path that names nothing: the nearest valid name
            {"axes": {"lights[0].source.duty_cycl": [0.1]}},
            ("lights[0].source.duty", None),
            "names no scene key: lights[0].source has no 'duty_cycl'; did you mean 'duty_cycle'?",
        ),
        (  # a value of another type than its key's: at the value's own line
            {"axes": {"camera.exposure_ms": [2, "long"]}},
            ("- long", None),
            "axes.camera.exposure_ms: camera.exposure_ms takes numbers",
        ),
        (
            {"scene": PHYSICAL, "axes": {"sensor.noise": [True, "maybe"]}},
            ("- maybe", None),
            "axes.sensor.noise: sensor.noise takes true or false",
        ),
        (
            {"axes": {"seed": [1]}, "sample": {"n": 2, "ranges": {"camera.exposure_ms": [1, 2]}}},
            ("axes", None),
            "give either axes (a grid) or sample (points), not both or neither",
        ),
        ({}, ("name", None), "give either axes (a grid) or sample (points), not both or neither"),
        (
            {"axes": {"camera.exposure_ms": [1, 2]}, "metrics": ["no_such_metric"]},
            ("- no_such_metric", None),
            "metrics[0]: ",
        ),
    ],
)
def test_a_bad_campaign_is_one_line_with_its_line(tmp_path, edit, at, said):
    campaign = {"name": "bad", "scene": SCENE, **edit}
    file = write(tmp_path, campaign)
    line = line_of(file, *at)
    message = error_of(["dataset", str(file), "-o", str(tmp_path / "o"), "-q"])
    if "not both or neither" in said:  # a rule of the whole file: the file's first line
        line = 1
    assert message.startswith(f"{file}:{line}: "), message
    assert said in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]  # nothing rendered


def test_the_campaign_schema_is_json_and_validate_knows_campaigns(tmp_path):
    rc, out, err = run_cli(["schema", "--campaign"])
    assert (rc, err) == (0, "")
    schema = json.loads(out)
    assert schema["title"] == "flickervideo campaign"
    assert {"scene", "axes", "sample", "metrics", "seed", "chunk_size", "frames", "formats"} <= set(
        schema["properties"]
    )
    assert run_cli(["schema", "--dataset"])[1] == out  # the dataset file is the campaign file
    file = write(
        tmp_path, {"name": "ok", "scene": PHYSICAL, "axes": {"sensor.noise": [True, False]}}
    )
    rc, out, err = run_cli(["validate", str(file)])
    assert (rc, err) == (0, "")
    assert out == (
        f"{file}: valid campaign 'ok': 2 renders of its inline scene (grid over sensor.noise; "
        "each checked), formats exr, mp4\n"  # a physical scene's default formats
    )
    assert load_campaign(file).values(1) == {"sensor.noise": False}


def test_a_large_grid_is_checked_on_every_pair_of_axes_at_load(tmp_path, monkeypatch):
    from flickervideo.campaign import checks

    monkeypatch.setattr(checks, "CHECK_ALL", 3)  # as if 12 configurations were millions
    axes = {
        "lights[0].source.edge": ["rc", "step"],
        "lights[0].source.hlc": [0.0, 0.001],
        "camera.exposure_ms": [1, 2, 3],
    }
    with pytest.raises(SceneError, match=r"in configuration 9 \(lights\[0\]\.source\.edge='step'"):
        campaign_from_dict({"scene": SCENE, "axes": axes}, base=tmp_path)
    plan = campaign_from_dict(
        {"scene": SCENE, "axes": axes | {"lights[0].source.hlc": [0.0]}}, base=tmp_path
    )
    ids = list(checks._pairs(plan.space))
    seen = [plan.values(i) for i in ids]
    pairs = {(v["lights[0].source.edge"], v["camera.exposure_ms"]) for v in seen}
    # every name with each end of the numbers, the other axes at their first values
    assert pairs == {("rc", 1.0), ("rc", 3.0), ("step", 1.0), ("step", 3.0)}
    assert len(ids) == 2 * 1 + 2 * 2 + 1 * 2  # (edge, hlc), (edge, exposure), (hlc, exposure)


def test_the_scenes_own_error_is_reported_where_the_scene_says_it(tmp_path):
    scene = SCENE | {"camera": SCENE["camera"] | {"fps": -30}}
    file = write(tmp_path, {"scene": scene, "axes": {"camera.exposure_ms": [1, 2]}})
    said = error_of(["validate", str(file)])
    assert said.startswith(f"{file}:{line_of(file, 'fps:')}: scene.camera.fps: "), said
    assert "configuration" not in said  # the values change nothing


def test_the_fingerprint_is_the_campaigns_not_its_files_layout(tmp_path):
    campaign = {"name": "same", "scene": SCENE, "axes": {"camera.exposure_ms": [1, 2]}}
    a = write(tmp_path, campaign, name="a.yaml")
    b = tmp_path / "b.yaml"
    b.write_text("# a comment moves every line\n" + a.read_text(encoding="utf-8"), "utf-8")
    plan_a, plan_b = load_campaign(a), load_campaign(b)
    assert plan_a.lines != plan_b.lines  # where errors point
    assert plan_a.fingerprint() == plan_b.fingerprint()  # what --resume compares
    edited = write(tmp_path, campaign | {"axes": {"camera.exposure_ms": [1, 3]}}, name="c.yaml")
    assert load_campaign(edited).fingerprint() != plan_a.fingerprint()


def test_each_chunk_checks_its_configurations_before_it_renders(tmp_path, monkeypatch):
    from flickervideo.campaign import checks
    from flickervideo.dataset import run_dataset

    # as if the grid were too large to check whole and the pairs missed configuration 2
    monkeypatch.setattr(checks, "CHECK_ALL", 0)
    monkeypatch.setattr(checks, "_pairs", lambda space: iter(()))
    campaign = {"name": "chunks", "scene": SCENE, "formats": ["exr"], "frames": 2,
                "chunk_size": 2, "axes": {"camera.exposure_ms": [1, 2, -1, 3]}}  # fmt: skip
    plan = campaign_from_dict(campaign, base=tmp_path)
    with pytest.raises(SceneError, match=r"-1\.0 in configuration 2 \(camera\.exposure_ms=-1\.0\)"):
        run_dataset(plan, tmp_path / "out", workers=1)
    partial = tmp_path / ".out.dataset-partial"  # kept for --resume: the first chunk's renders
    assert sorted(p.name for p in (partial / "renders").iterdir()) == ["000000", "000001"]
