"""The human23 fit (`fit_tree.py`): its forward kinematics and Jacobian, the camera-to-root
assumption, the round trip (random poses within the limits -> landmarks in MediaPipe's camera axes
-> fitted angles), video warm start, and the pipeline writing a human23 motion."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.extraction.angles import mirror
from sila_core.extraction.fit import FitConfig
from sila_core.extraction.fit_tree import (
    CAMERA_TO_ROOT,
    fit_tree_series,
    fitted_landmarks,
    tree_skeleton,
)
from sila_core.extraction.mediapipe_hands import HandDetection
from sila_core.extraction.pipeline import ExtractionConfig, motion_from_detections
from sila_core.model.kinematics import HandKinematics

HAND = "human23"
POSES = 40
IMAGE_SCALE = 2.0  # normalised image units per metre
# Round trip with noise sigma on world x, y and image x, y, 3 sigma on world depth (metres).
NOISE_M = 0.0005
# Measured 2026-12-23 (100 poses, seed 5): landmark RMS against the true (noise-free) landmarks
# median 0.76 mm, worst 1.21 mm; forearm and wrist angles mean 0.004-0.007 rad, worst 0.041 rad.
MAX_RMS_MM = 2.0
MAX_WRIST_RAD = 0.1


def _observe(q: np.ndarray, sigma: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """True world landmarks and the observed world and image landmarks of human23 at q: its forward
    kinematics taken into MediaPipe's camera axes (the inverse of CAMERA_TO_ROOT), 5% larger than
    the model, centred as MediaPipe's world landmarks are, and offset in the image."""
    root = HandKinematics(hand=HAND).landmarks(q)
    true = 1.05 * root @ CAMERA_TO_ROOT  # rows: p_camera = CAMERA_TO_ROOT.T @ p_root
    true -= true.mean(axis=0)
    world = true + rng.normal(scale=(sigma, sigma, 3 * sigma), size=true.shape)
    image = IMAGE_SCALE * (true[:, :2] + rng.normal(scale=sigma, size=(21, 2))) + 0.5
    return true, world, image


def _config(sigma: float) -> FitConfig:
    s = max(sigma, 1e-4)
    return FitConfig(image_noise_m=s, world_xy_noise_m=s, world_z_noise_m=3 * s, knuckle_offset_m=0.0)


def test_skeleton_is_the_hand_and_its_jacobian() -> None:
    sk = tree_skeleton(HAND)
    kin = HandKinematics(hand=HAND)
    q = np.random.default_rng(1).uniform(sk.lower, sk.upper)
    x, jac = sk.points_and_jacobian(q)
    np.testing.assert_allclose(x, (CAMERA_TO_ROOT.T @ kin.landmarks(q).T).T, atol=1e-12)
    eps = 1e-6
    numeric = np.stack([(sk.points(q + eps * e) - sk.points(q - eps * e)) / (2 * eps) for e in np.eye(sk.num_joints)], -1)
    np.testing.assert_allclose(jac, numeric, atol=1e-8)
    np.testing.assert_allclose(sk.points_batch(np.stack([q, q]))[1], x, atol=1e-12)


def test_camera_to_root_is_the_stated_assumption() -> None:
    """A proper rotation; at zero angles, seen by the camera, human23 is a right hand held up palm
    out: fingers up the image (-y), thumb on the image's right (+x), palm toward the camera (-z)."""
    np.testing.assert_allclose(CAMERA_TO_ROOT @ CAMERA_TO_ROOT.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(CAMERA_TO_ROOT) == pytest.approx(1.0)
    x = tree_skeleton(HAND).points(np.zeros(23))
    up = x[12] - x[0]  # wrist -> middle tip
    assert up[1] < -0.15 and abs(up[0]) < 0.02
    assert x[4, 0] - x[0, 0] > 0.05  # thumb tip right of the wrist
    assert x[4, 2] < x[0, 2]  # the thumb, on the palm's side, nearer the camera


def test_wrist_start_recovers_the_palm() -> None:
    sk = tree_skeleton(HAND)
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.uniform(sk.lower, sk.upper)
        np.testing.assert_allclose(sk.wrist_start(sk.points(q))[list(sk.wrist)], q[list(sk.wrist)], atol=1e-9)


@pytest.mark.parametrize("sigma", [0.0, NOISE_M])
def test_round_trip(sigma: float) -> None:
    sk = tree_skeleton(HAND)
    rng = np.random.default_rng(5)
    rms, err = [], []
    for _ in range(POSES):
        q = rng.uniform(sk.lower, sk.upper)
        true, world, image = _observe(q, sigma, rng)
        fit = fit_tree_series(HAND, world[None], image[None], config=_config(sigma), sequential=False).fits[0]
        assert fit is not None
        fw, _ = fitted_landmarks(sk, fit.params)
        rms.append(float(np.sqrt(((fw - true) ** 2).sum(axis=1).mean())) * 1e3)
        err.append(np.abs(fit.angles - q))
    rms_a, err_a = np.array(rms), np.array(err)
    wrist = err_a[:, list(sk.wrist)]
    print(f"\nhuman23 round trip, noise {sigma * 1e3:g} mm: landmark RMS median {np.median(rms_a):.3f} mm, "
          f"worst {rms_a.max():.3f} mm; forearm/wrist error mean {wrist.mean():.4f}, worst {wrist.max():.4f} rad; "
          f"all joints mean {err_a.mean():.4f}, worst {err_a.max():.3f} rad")
    if sigma == 0:
        assert rms_a.max() < 1e-3 and err_a.max() < 1e-4
    else:
        assert rms_a.max() < MAX_RMS_MM and wrist.max() < MAX_WRIST_RAD


def test_video_warm_start_left_hand_and_gap() -> None:
    sk = tree_skeleton(HAND)
    rng = np.random.default_rng(3)
    a, b = rng.uniform(sk.lower, sk.upper, size=(2, sk.num_joints))
    q = a + np.linspace(0, 1, 12)[:, None] * (b - a)  # a smooth motion between two poses
    obs = [_observe(p, NOISE_M, np.random.default_rng(7)) for p in q]
    world, image = np.array([o[1] for o in obs]), np.array([o[2] for o in obs])
    cfg = _config(NOISE_M)
    seq = fit_tree_series(HAND, world, image, config=cfg, sequential=True).fits
    indep = fit_tree_series(HAND, world, image, config=cfg, sequential=False).fits
    angles = np.array([f.angles for f in seq])
    np.testing.assert_array_equal(angles, fit_tree_series(HAND, world, image, config=cfg).angles)  # deterministic
    assert np.abs(angles - q).mean() < 0.05
    assert sum(f.evaluations for f in seq[1:]) < sum(f.evaluations for f in indep[1:])
    world[5] = np.nan
    gap = fit_tree_series(HAND, world, image, config=cfg).angles
    assert np.isnan(gap[5]).all() and np.isfinite(gap[6]).all()
    # A left hand: mirrored landmarks give the same angles.
    left = fit_tree_series(HAND, mirror(world[:3]), image[:3] * np.array([-1.0, 1.0]), right=False, config=cfg).angles
    np.testing.assert_allclose(left, gap[:3], atol=1e-6)


def test_pipeline_writes_a_human23_motion(tmp_path) -> None:  # noqa: ANN001
    from sila_core.motion import load_parquet  # noqa: PLC0415

    sk = tree_skeleton(HAND)
    rng = np.random.default_rng(8)
    a, b = rng.uniform(0.5 * sk.lower, 0.5 * sk.upper, size=(2, sk.num_joints))
    q = a + np.linspace(0, 1, 20)[:, None] * (b - a)
    per_frame = []
    for p in q:
        _, world, image = _observe(p, 0.0, rng)
        lm = np.column_stack([image, np.zeros(21)])
        per_frame.append([HandDetection("Left", 1.0, True, lm, world)])
    config = ExtractionConfig(hand_model=HAND, fps=25.0)
    src = tmp_path / "clip.mp4"
    src.write_bytes(b"not read: sha256 only")
    result = motion_from_detections(src, per_frame, 25.0, config)
    m = result.motion
    assert m.hand_model == HAND and m.angles.shape[1] == 23 and result.raw_angles.shape == (20, 23)
    assert "human23" in m.metadata["angles_method"]
    readout = json.loads(m.metadata["readout"])
    assert readout["hand_model"] == HAND and "V" in readout["library"]  # human23's alphabet (V and 2 one class)
    # Clean landmarks, the default FitConfig (its 8 mm knuckle allowance and 0.3 rad prior): 0.031 rad worst.
    assert np.abs(result.raw_angles - q).max() < 0.06
    saved = load_parquet(m.save(tmp_path / "m.parquet"))
    assert saved.hand_model == HAND and saved.angles.shape == m.angles.shape
    from orchestrator.cli import main  # noqa: PLC0415

    assert main(["read", str(tmp_path / "m.parquet")]) == 0  # read in human23's alphabet, by fingertips


def test_config_refuses_what_human23_lacks() -> None:
    with pytest.raises(ConfigError, match="hand_model"):
        ExtractionConfig(hand_model="nope")
    with pytest.raises(ConfigError, match="fit only"):
        ExtractionConfig(hand_model=HAND, method="vectors")
    with pytest.raises(ConfigError, match="contact projection"):
        ExtractionConfig(hand_model=HAND, feasible=True)
    assert ExtractionConfig().hand_model == "paper15"


@pytest.mark.parametrize(
    ("extra", "message"),
    [(["--method", "vectors"], "fit only"), (["--hand-model", "paper16"], "invalid choice")],
)
def test_cli_hand_model_refusals(extra: list[str], message: str, tmp_path, capsys: pytest.CaptureFixture[str]) -> None:  # noqa: ANN001
    import cv2  # noqa: PLC0415

    from orchestrator.cli import main  # noqa: PLC0415

    image = tmp_path / "hand.png"
    cv2.imwrite(str(image), np.full((32, 32, 3), 200, dtype=np.uint8))
    out = tmp_path / "m.parquet"
    extra = [str(tmp_path / e) if e.endswith(".rrd") else e for e in extra]
    argv = ["extract", str(image), "--out", str(out), "--quiet"]
    argv += extra if "--hand-model" in extra else ["--hand-model", HAND, *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()


def test_real_photos_fit_closer_on_human23(shared_data) -> None:  # noqa: ANN001
    """The 20 photos of the digit 5 (all detected): a static human23 motion, fingers open, and the
    fitted landmarks nearer MediaPipe's than paper15's are (benchmarks/extraction_hands.py measured,
    2026-12-23, on these 20: world RMS median 19.2 mm against 23.8; image 6.4 against 9.9)."""
    from sila_core.extraction.fit import (
        fit_frames,  # noqa: PLC0415
        right_handed,  # noqa: PLC0415
    )
    from sila_core.extraction.fit import fitted_landmarks as paper15_landmarks  # noqa: PLC0415
    from sila_core.extraction.pipeline import extract_images  # noqa: PLC0415

    folder = shared_data / "images" / "asl_digits" / "Dataset" / "5"
    if not folder.is_dir():
        pytest.skip(f"{folder} not found")
    result = extract_images(folder, ExtractionConfig(hand_model=HAND))
    m = result.motion
    assert m.hand_model == HAND and m.angles.shape[1] == 23 and result.detection_rate == 1.0
    shape = np.array([float(v) for v in m.metadata["shape_angles"].split()])
    names = m.joint_names
    finger_flexion = [shape[names.index(f"{f}_{j}")] for f in ("index", "middle", "ring", "pinky") for j in ("pip", "dip")]
    assert max(finger_flexion) < 0.5, finger_flexion
    sk = tree_skeleton(HAND)
    rms = {"paper15": [], HAND: []}
    for i in np.flatnonzero(result.detected):
        world = result.world_landmarks[i][None]
        xy = result.image_landmarks[i, :, :2][None]  # 100x100 photos: aspect 1, no correction
        right = result.hand == "right"
        world_r, _ = right_handed(world, xy, right)
        fw = paper15_landmarks(fit_frames(world, xy, right, sequential=False)[0].params)[0]
        rms["paper15"].append(np.sqrt(((fw - world_r[0]) ** 2).sum(axis=1).mean()))
        fw = fitted_landmarks(sk, fit_tree_series(HAND, world, xy, right, sequential=False).fits[0].params)[0]
        rms[HAND].append(np.sqrt(((fw - world_r[0]) ** 2).sum(axis=1).mean()))
    med = {k: 1e3 * float(np.median(v)) for k, v in rms.items()}
    print(f"\ndigit 5 photos: world RMS median paper15 {med['paper15']:.1f} mm, human23 {med[HAND]:.1f} mm")
    assert med[HAND] < med["paper15"]
