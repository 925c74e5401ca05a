"""Bad input straight into sila_core: its readers and configs raise a one-line SiLaError subclass
naming the file or key and what was expected, with no orchestrator in between."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from train_helpers import tiny

from sila_core.errors import ConfigError, MotionError, PolicyError, SiLaError
from sila_core.learning import TrainConfig, load_policy, train
from sila_core.learning.checkpoints import POLICY_META
from sila_core.motion import ReferenceMotion, load_deepmimic, load_motion, load_parquet, shipped_motion_path
from sila_core.motion.reference import MAX_FRAME_S, MIN_FRAME_S
from sila_core.motion.words import compose

SHIPPED_A = shipped_motion_path("A")
FRAME = [0.03, 0, 0.9, 0, 1, 0, 0, 0] + [0.5] * 15


def _one_line(exc: SiLaError, *words: str, limit: int = 400) -> str:
    msg = str(exc)
    assert "\n" not in msg and len(msg) < limit, msg
    for w in words:
        assert w in msg, (w, msg)
    return msg


# ---- Parquet -------------------------------------------------------------------------------------
def _parquet(tmp_path: Path, column: str | None = None, values: Callable[[int], pa.Array] | None = None,
             meta: dict[bytes, bytes] | None = None, table: pa.Table | None = None) -> Path:
    t = pq.read_table(SHIPPED_A) if table is None else table
    m = dict(pq.read_table(SHIPPED_A).schema.metadata)
    if column is not None and values is not None:
        t = t.set_column(t.column_names.index(column), column, values(len(t)))
    path = tmp_path / "m.parquet"
    pq.write_table(t.replace_schema_metadata({**m, **(meta or {})}), path)
    return path


def _times(values: Callable[[np.ndarray], None]) -> Callable[[int], pa.Array]:
    def make(n: int) -> pa.Array:
        t = np.arange(n) * 0.03
        values(t)
        return pa.array(t)
    return make


@pytest.mark.parametrize(("column", "values", "meta", "says"), [
    ("time", _times(lambda t: t.__setitem__(3, np.nan)), None, "time of frame 3 is nan"),
    ("time", _times(lambda t: t.__setitem__(slice(None), t[::-1])), None, "expected strictly increasing"),
    ("time", _times(lambda t: t.__setitem__(slice(None), 0.0)), None, "expected strictly increasing"),
    ("time", _times(lambda t: t.__setitem__(slice(None), t * 2)), None, "expected the frame duration"),
    (None, None, {b"sila.fps": b"abc"}, "sila.fps 'abc', expected a number"),
    (None, None, {b"sila.fps": b"-30"}, "expected a positive number"),
    (None, None, {b"sila.fps": b"10.0"}, "disagree"),
    (None, None, {b"sila.loop": b"sideways"}, "sila.loop 'sideways', expected one of wrap, none"),
    (None, None, {b"sila.format": b"sila-motion-99"}, "sila.format 'sila-motion-99', expected sila-motion-1"),
])
def test_parquet_motions_are_validated_completely(tmp_path: Path, column, values, meta, says: str) -> None:
    path = _parquet(tmp_path, column, values, meta)
    with pytest.raises(MotionError) as err:
        load_motion(path)
    assert _one_line(err.value, says).startswith(f"{path}: ")


def test_deepmimic_loop_and_frame_durations_are_validated(tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"Loop": "sideways", "Frames": [FRAME] * 3}))
    with pytest.raises(MotionError) as err:
        load_motion(path)
    _one_line(err.value, '"Loop" \'sideways\', expected one of wrap, none')
    path.write_text(json.dumps({"Loop": "wrap", "Frames": [FRAME, [0.3] + FRAME[1:], FRAME, FRAME]}))
    with pytest.raises(MotionError) as err:
        load_motion(path)
    _one_line(err.value, "frame 1 lasts 0.3 s")
    path.write_text(json.dumps({"Loop": "none", "Frames": [FRAME] * 3}))
    assert load_motion(path).loop is False


@pytest.mark.parametrize("name", ["m.txt", "m.json", "m"])
def test_parquet_content_under_another_name_is_refused(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    path.write_bytes(SHIPPED_A.read_bytes())
    with pytest.raises(MotionError) as err:
        load_motion(path)
    _one_line(err.value, "holds Parquet but is named", "expected a .parquet name")


def test_only_regular_files_are_read(tmp_path: Path) -> None:
    import os

    fifo = tmp_path / "m.parquet"
    os.mkfifo(fifo)  # opening it would wait for a writer forever
    with pytest.raises(MotionError) as err:
        load_motion(fifo)
    _one_line(err.value, "is a special file")
    loop = tmp_path / "loop.parquet"
    loop.symlink_to(loop)
    with pytest.raises(MotionError) as err:
        load_motion(loop)
    _one_line(err.value, "a symlink loop")
    dangling = tmp_path / "gone.parquet"
    dangling.symlink_to(tmp_path / "nothing.parquet")
    with pytest.raises(MotionError) as err:
        load_motion(dangling)
    _one_line(err.value, "a symlink to nothing")
    from orchestrator.safe_yaml import load_file

    os.mkfifo(tmp_path / "p.zip")
    os.mkfifo(tmp_path / "s.yaml")
    for read, error in ((lambda: load_policy(tmp_path / "p.zip"), PolicyError),
                        (lambda: load_file(tmp_path / "s.yaml"), ConfigError)):
        with pytest.raises(error) as err:
            read()
        _one_line(err.value, "is a special file")


def test_an_angle_is_reported_with_its_sign() -> None:
    angles = np.full((3, 15), 0.5)
    angles[1, 2] = -50.0
    with pytest.raises(MotionError) as err:
        ReferenceMotion("x", angles, 0.03)
    _one_line(err.value, "angle -50.000 is beyond +/-pi")


@pytest.mark.parametrize(("column", "values", "holds"), [
    ("index_pip", lambda n: pa.array([f"x{i}" for i in range(n)]), "string"),
    ("index_pip", lambda n: pa.array([[1.0, 2.0]] * n), "list"),
    ("thumb_mcp", lambda n: pa.array([True] * n), "bool"),
    ("time", lambda n: pa.array(["t"] * n), "string"),
])
def test_parquet_columns_that_are_not_numbers(tmp_path: Path, column: str, values, holds: str) -> None:
    path = _parquet(tmp_path, column, values)
    with pytest.raises(MotionError) as err:
        load_parquet(path)
    msg = _one_line(err.value, f"column {column} holds {holds}", "expected numbers")
    assert msg.startswith(f"{path}: ")


def test_a_parquet_column_given_twice(tmp_path: Path) -> None:
    t = pq.read_table(SHIPPED_A)
    path = _parquet(tmp_path, table=t.append_column("index_pip", t.column("index_pip")))
    with pytest.raises(MotionError) as err:
        load_motion(path)
    assert _one_line(err.value, "not a readable Parquet file").startswith(f"{path}: ")  # pyarrow refuses it


@pytest.mark.parametrize(("value", "words"), [
    (b"fast", ["sila.frame_duration 'fast'", "expected a number of seconds"]),
    (b"", ["sila.frame_duration ''"]),
    (b"1e-300", ["frame duration 1e-300 s", "expected 0.0001 to 60 s"]),
    (b"nan", ["frame duration nan s"]),
    (b"inf", ["frame duration inf s"]),
    (b"-0.03", ["frame duration -0.03 s"]),
    (b"1e300", ["frame duration 1e+300 s"]),
])
def test_parquet_frame_durations(tmp_path: Path, value: bytes, words: list[str]) -> None:
    path = _parquet(tmp_path, meta={b"sila.frame_duration": value})
    with pytest.raises(MotionError) as err:
        load_motion(path)
    assert _one_line(err.value, *words).startswith(f"{path}: ")


def test_an_edited_copy_of_a_shipped_motion_is_named_by_its_own_path(tmp_path: Path) -> None:
    def with_nan(n: int) -> pa.Array:
        values = pq.read_table(SHIPPED_A).column("index_pip").to_numpy().copy()
        values[2] = np.nan
        return pa.array(values)

    path = _parquet(tmp_path, "index_pip", with_nan)
    with pytest.raises(MotionError) as err:
        load_parquet(path)
    assert str(err.value).startswith(f"{path}: 1 angle value(s) are NaN")
    assert "sila_core.motion.letters" not in str(err.value)  # the original's embedded source text


def test_parquet_metadata_that_is_not_utf8(tmp_path: Path) -> None:
    path = _parquet(tmp_path, meta={b"sila.name": b"\xff\xfe\x00"})
    with pytest.raises(MotionError) as err:
        load_parquet(path)
    assert _one_line(err.value, "metadata 'sila.name' is not UTF-8 text").startswith(f"{path}: ")


def test_a_folder_or_an_unreadable_name(tmp_path: Path) -> None:
    for call in (load_parquet, load_motion):
        with pytest.raises(MotionError) as err:
            call(tmp_path)
        _one_line(err.value, str(tmp_path), "is a folder")
    with pytest.raises(MotionError) as err:
        load_motion(tmp_path / ("x" * 300))  # longer than a file name may be
    _one_line(err.value, "cannot be read (File name too long)", limit=800)


# ---- DeepMimic JSON ------------------------------------------------------------------------------
def _json(tmp_path: Path, text: str | bytes) -> Path:
    path = tmp_path / "m.json"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def _frames(*frames: list) -> str:
    return json.dumps({"Loop": "wrap", "Frames": list(frames)})


@pytest.mark.parametrize(("text", "words"), [
    (_frames(FRAME, FRAME).replace("0.9", "9" * 5000, 1), ["too many digits"]),  # Python's int-digits limit
    (_frames(FRAME, FRAME).replace("0.9", "9" * 400, 1), ["frame 0 value 2", "out of range"]),  # overflows a float
    (_frames(FRAME, FRAME).replace("0.9", "9" * 400 + ".5", 1), ["frame 0 value 2", "NaN or inf"]),  # reads as inf
    (_frames(FRAME, FRAME).replace("0.9", "1e400", 1), ["frame 0 value 2", "NaN or inf"]),
    (_frames(FRAME[:-1] + [1e400], FRAME), ["frame 0 value 22", "NaN or inf"]),
    ("[" * 200_000 + "]" * 200_000, ["nested too deeply"]),
    ('{"Frames": ' + "[" * 100_000 + "]" * 100_000 + "}", ["nested too deeply"]),
    (_frames(FRAME[:-1] + [True], FRAME), ["frame 0 value 22", "non-numeric", "True"]),
    (_frames(FRAME[:-1] + [None], FRAME), ["frame 0 value 22", "non-numeric"]),
    (_frames(FRAME[:-1] + [[0.5]], FRAME), ["frame 0 value 22", "non-numeric"]),
    (_frames([1e-300] + FRAME[1:], [1e-300] + FRAME[1:]), ["frame duration 1e-300 s", "expected 0.0001 to 60 s"]),
    (_frames([-1.0] + FRAME[1:], FRAME, FRAME), ["frame durations must be positive"]),
    (b"\xff\xfe\x00garbage", ["not text"]),
])
def test_deepmimic_damage(tmp_path: Path, text: str | bytes, words: list[str]) -> None:
    path = _json(tmp_path, text)
    for call in (load_deepmimic, load_motion):
        with pytest.raises(MotionError) as err:
            call(path)
        assert _one_line(err.value, *words).startswith(f"{path}: ")


# ---- ReferenceMotion -----------------------------------------------------------------------------
@pytest.mark.parametrize("duration", [1e-300, 0.0, -1.0, float("nan"), float("inf"), MAX_FRAME_S * 1.01,
                                      MIN_FRAME_S * 0.99, "0.03", True, None, [0.03]])
def test_reference_motion_refuses_frame_durations_outside_the_range(duration) -> None:
    with pytest.raises(MotionError) as err:
        ReferenceMotion("m", np.full((3, 15), 1.0), duration, source="my source")
    _one_line(err.value, "my source: frame duration", "expected")


@pytest.mark.parametrize("duration", [MIN_FRAME_S, 1 / 240, 1.0, MAX_FRAME_S, np.float32(0.03), 1])
def test_reference_motion_accepts_the_range_ends(duration) -> None:
    assert ReferenceMotion("m", np.full((3, 15), 1.0), duration).frame_duration == pytest.approx(float(duration))


# ---- words ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(("text", "words"), [
    ("héllo", ["character 'É' in 'héllo' has no handshape"]),
    ("", ["text: ''", "expected letters"]),
    ("   ", ["text: '   '"]),
    ("A\nB", ["character '\\n'"]),
    ("A" * 100_000, ["text: 100000 characters, expected at most 500"]),
    ("é" * 400, ["character 'É'", "..."]),  # the text shown cut
    (None, ["text: None"]),
])
def test_compose_refuses_text_it_cannot_spell(text, words: list[str]) -> None:
    with pytest.raises(ConfigError) as err:
        compose(text)
    _one_line(err.value, *words)


def test_a_motion_is_not_saved_over_a_folder(tmp_path: Path) -> None:
    with pytest.raises(MotionError) as err:
        compose("AB").save(tmp_path)
    _one_line(err.value, str(tmp_path), "is a folder")
    assert list(tmp_path.iterdir()) == []


# ---- policies ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def policy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real policy zip: the tiny config saved untrained."""
    folder = tmp_path_factory.mktemp("policy")
    return train(tiny(total_steps=0), load_motion(SHIPPED_A), folder).model_path


def _with_entry(src: Path, dst: Path, name: str, data: bytes | None) -> Path:
    """`src` with entry `name` replaced by `data` (removed when None)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.namelist():
            if item != name:
                zout.writestr(item, zin.read(item))
        if data is not None:
            zout.writestr(name, data)
    return dst


def _meta_with(policy: Path, change: Callable[[dict], None]) -> bytes:
    with zipfile.ZipFile(policy) as zf:
        meta = json.loads(zf.read(POLICY_META))
    change(meta)
    return json.dumps(meta).encode()


def _set(key: str, value: object) -> Callable[[dict], None]:
    def change(meta: dict) -> None:
        node = meta
        *parents, last = key.split(".")
        for k in parents:
            node = node[k]
        node[last] = value
    return change


def test_the_fixture_policy_loads(policy: Path) -> None:
    assert load_policy(policy).features == "tracking"


@pytest.mark.parametrize(("entry", "data", "words"), [
    (POLICY_META, b"{oops", [f"{POLICY_META} is not readable JSON"]),
    (POLICY_META, b"\xff\xfe\xfd", [f"{POLICY_META} is not readable JSON"]),
    (POLICY_META, b"[1, 2]", [f"{POLICY_META} holds a JSON list, expected a JSON object"]),
    (POLICY_META, b"{}", ["trained for observations of shape"]),  # every key missing: read as a plain SB3 zip
    (POLICY_META, lambda p: _meta_with(p, lambda m: m.pop("policy_features")), ["observation layout"]),
    (POLICY_META, lambda p: _meta_with(p, _set("obs_layout", 5)), ["obs_layout is 5, expected a string"]),
    (POLICY_META, lambda p: _meta_with(p, _set("policy_features", ["tracking"])), ["policy_features is ['tracking']"]),
    (POLICY_META, lambda p: _meta_with(p, _set("algo", "dqn")), ["policy class 'dqn'"]),
    (POLICY_META, lambda p: _meta_with(p, _set("action_repeat", "2")), ["action_repeat is '2', expected an integer"]),
    (POLICY_META, lambda p: _meta_with(p, _set("normalizer", [1])), ["normalizer is [1], expected a JSON object"]),
    (POLICY_META, lambda p: _meta_with(p, lambda m: m["normalizer"].pop("mean")), ["normalizer: no 'mean'"]),
    (POLICY_META, lambda p: _meta_with(p, _set("normalizer.var", "x")), ["normalizer: values that are not numbers"]),
    (POLICY_META, lambda p: _meta_with(p, _set("normalizer.mean", [0.0] * 3)), ["normalizer: mean has shape (3,)"]),
    (POLICY_META, lambda p: _meta_with(p, _set("normalizer.epsilon", 10**400)), ["normalizer: values that are not"]),
    (POLICY_META, lambda p: _meta_with(p, lambda m: m["normalizer"]["var"].__setitem__(0, -1.0)),
     ["normalizer: NaN, inf or negative statistics"]),
    (POLICY_META, lambda p: _meta_with(p, _set("env.bogus", 1)), [f"{POLICY_META} env: ", "unknown key(s) bogus"]),
    (POLICY_META, lambda p: _meta_with(p, _set("env.episode_steps", "x")), [f"{POLICY_META} env.episode_steps: 'x'"]),
    (POLICY_META, lambda p: _meta_with(p, _set("env", "residual")), ["env is 'residual', expected a JSON object"]),
    ("data", b"{not json", ["SB3 data is not readable JSON"]),
    ("data", b"[]", ["SB3 data holds a JSON list"]),
    ("policy.pth", b"\x00" * 10, ["SB3 could not load it"]),
    ("policy.pth", None, ["a zip without SB3's data and policy.pth"]),
])
def test_damaged_policy_zips(policy: Path, tmp_path: Path, entry: str, data, words: list[str]) -> None:
    path = _with_entry(policy, tmp_path / "damaged.zip", entry, data(policy) if callable(data) else data)
    with pytest.raises(PolicyError) as err:
        load_policy(path)
    assert _one_line(err.value, *words).startswith(f"{path}: ")


def test_a_zip_whose_bytes_were_altered(policy: Path, tmp_path: Path) -> None:
    # sila_policy.json stored last, deflated: flip bytes inside its compressed stream.
    path = _with_entry(policy, tmp_path / "flipped.zip", POLICY_META, _meta_with(policy, lambda m: None))
    raw = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as zf:
        info = zf.getinfo(POLICY_META)
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    for k in range(start + 5, start + 25):
        raw[k] ^= 0xFF
    path.write_bytes(bytes(raw))
    with pytest.raises(PolicyError) as err:
        load_policy(path)
    assert _one_line(err.value, "a damaged zip archive").startswith(f"{path}: ")


def test_a_truncated_or_foreign_file(policy: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.zip"
    cut.write_bytes(policy.read_bytes()[: policy.stat().st_size // 2])
    text = tmp_path / "text.zip"
    text.write_text("hello")
    for path in (cut, text, tmp_path / "missing.zip", tmp_path):
        with pytest.raises(PolicyError) as err:
            load_policy(path)
        assert _one_line(err.value, "expected").startswith(f"{path}: ")


# ---- TrainConfig ---------------------------------------------------------------------------------
@pytest.mark.parametrize(("algo", "params", "words"), [
    ("ppo", {"gamma": float("inf")}, ["algo_params.gamma: inf", "[0, 1]"]),
    ("ppo", {"gamma": 2.0}, ["algo_params.gamma: 2.0"]),
    ("ppo", {"n_steps": 1}, ["algo_params.n_steps: 1", "[2, "]),
    ("ppo", {"batch_size": 1}, ["algo_params.batch_size: 1"]),
    ("ppo", {"clip_range": -1.0}, ["algo_params.clip_range: -1.0", "(0, 10]"]),
    ("ppo", {"max_grad_norm": -1.0}, ["algo_params.max_grad_norm: -1.0"]),
    ("ppo", {"n_epochs": 0.5}, ["algo_params.n_epochs: 0.5", "integer"]),
    ("ppo", {"ent_coef": "auto"}, ["algo_params.ent_coef: 'auto'"]),  # "auto" is SAC's only
    ("ppo", {"learning_rate": 10**400}, ["algo_params.learning_rate: an integer of about 400 digits"]),
    ("ppo", {"learning_rate": -(10**5000)}, ["algo_params.learning_rate: an integer of about", "positive number"]),
    ("ppo", {"learning_rate": 0}, ["algo_params.learning_rate: 0, expected a positive number"]),
    ("sac", {"ent_coef": -1.0}, ["algo_params.ent_coef: -1.0"]),
    ("sac", {"ent_coef": "auto_x"}, ["algo_params.ent_coef: 'auto_x'"]),
    ("sac", {"tau": 0.0}, ["algo_params.tau: 0.0"]),
    ("sac", {"train_freq": 0}, ["algo_params.train_freq: 0"]),
    ("sac", {"buffer_size": 0}, ["algo_params.buffer_size: 0"]),
])
def test_train_config_refuses_sb3_values_out_of_range(algo: str, params: dict, words: list[str]) -> None:
    with pytest.raises(ConfigError) as err:
        TrainConfig.from_preset(algo, "fast", algo_params=params)
    _one_line(err.value, *words)


@pytest.mark.parametrize(("over", "words"), [
    ({"reward_offset": 10**400}, ["reward_offset: an integer of about 400 digits", "finite number"]),
    ({"eval_steps": 10**5000}, ["eval_steps: an integer of about", "at most 2000"]),
    ({"algo": "x" * 10_000}, ["algo: 'xxx", "expected one of ppo, sac"]),
])
def test_train_config_messages_stay_short(over: dict, words: list[str]) -> None:
    with pytest.raises(ConfigError) as err:
        TrainConfig(**over)
    _one_line(err.value, *words)


def test_train_config_accepts_the_sb3_range_ends() -> None:
    cfg = TrainConfig.from_preset("ppo", algo_params={"gamma": 1.0, "n_steps": 2, "batch_size": 2, "ent_coef": 0})
    assert cfg.algo_params["gamma"] == 1.0
    assert TrainConfig.from_preset("sac", algo_params={"ent_coef": "auto_0.1"}, compiled_update=False, overlap_updates=False).algo == "sac"
