"""`sila-orchestrate spell`: score, read-out, outputs, and one-line errors that write nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from orchestrator.cli import main
from sila_core.motion import load_motion
from sila_core.motion.words import letter_holds


def test_spell_prints_the_score_and_the_reading_as_json(capsys, tmp_path: Path) -> None:
    out = tmp_path / "word.parquet"
    assert main(["spell", "HI 2", "--rate", "4", "--controller", "retargeting", "--json", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["read"] == data["expected"] == "UIU"  # H is read as its twin U and data["letters_correct"] == 3
    assert 1500 < data["score_per_2000"] < 2000 and data["character_error_rate"] == 0.0
    assert [h.char for h in letter_holds(load_motion(out))] == ["H", "I", "2"]


def test_spell_records_the_letters_signed_and_read(capsys, tmp_path: Path) -> None:
    from orchestrator.recordings import recording_entities

    rrd = tmp_path / "rec" / "word.rrd"
    rrd.parent.mkdir()
    assert main(["spell", "BAD", "--record", str(rrd)]) == 0
    assert "read 'BAD'" in capsys.readouterr().out
    entities = recording_entities(rrd)
    # The composer's moves (B to A detours around the thumb) and the contact depth per step.
    assert {"/spelling/signed", "/spelling/read", "/spelling/moves", "/contact/penetration"} <= entities


@pytest.mark.parametrize("argv, message", [
    (["spell", "HELLO?"], "character '?' in 'HELLO?' has no handshape"),
    (["spell", "AB", "--rate", "0"], "spelling rate: 0.0, expected a number in"),
    (["spell", "AB", "--policy", "nowhere.zip", "--controller", "lookahead"], "a saved policy is its own controller"),
    (["spell", "AB", "--policy", "nowhere.zip"], "no such file"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(argv, message, capsys, tmp_path: Path) -> None:
    out, rrd = tmp_path / "w.parquet", tmp_path / "w.rrd"
    assert main([*argv, "--out", str(out), "--record", str(rrd)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("hand", ["human23", "shadow"])
def test_vox_quiz_jumpy_reads_back_the_text_itself(hand: str, capsys) -> None:
    # Against the text, not against twin classes: on the human-range hand V, Q, Z, J and P are
    # each their own sign, and on Shadow's its wrist draws J and Z, so the template read-out
    # must name each letter as written.
    assert main(["spell", "VOX QUIZ JUMPY", "--hand-model", hand, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["text_classes"] == "VOXQUIZJUMPY"
    assert doc["templates"]["read"] == "VOXQUIZJUMPY" and doc["templates"]["character_error_rate"] == 0.0


def test_a_hand_model_that_contradicts_the_motion_is_one_line(capsys, tmp_path: Path) -> None:
    from sila_core.motion import random_motion

    path = random_motion(2, hand="human23").save(tmp_path / "h.parquet")
    assert main(["evaluate", str(path), "--steps", "50", "--hand-model", "paper15"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is for hand model 'human23', expected the same hand" in err[0]
    assert main(["evaluate", str(path), "--steps", "50", "--json"]) == 0  # the motion's own hand
    assert json.loads(capsys.readouterr().out)["steps"] == 50
    out = tmp_path / "run"
    assert main(["train", str(path), "--steps", "64", "--hand-model", "paper15", "--out", str(out)]) == 2
    assert not out.exists()
