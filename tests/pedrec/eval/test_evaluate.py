"""pedrec eval: decode path, flip test, oracle-perfect scores, allocentric conversion, COCO spec, outputs, sim2real."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pedrec.codecs import encode_joints_3d, encode_orientation
from pedrec.dataset.spec import open_samples, parse_spec
from pedrec.dataset.testing import make_dataset
from pedrec.eval.decode import Predictions, circular_mean_deg, decode_outputs, merge_flip, unflip_predictions
from pedrec.eval.evaluate import evaluate_samples
from pedrec.geometry import (
    angular_error,
    camera_to_allocentric_phi,
    flip_joint_flags,
    flip_joints_3d,
    flip_orientation,
)
from pedrec.skeleton import FLIP_PERMUTATION, NUM_JOINTS
from pedrec.transforms.augment import AugmentParams, encode_sample
from pedrec.transforms.crops import BOX_PADDING, box_to_center_size, crop_affine, transform_points

pytestmark = pytest.mark.usefixtures("one_torch_thread")

INPUT = (64, 48)
REQUIRED_KEYS = ("mpjpe_mm", "pmpjpe_mm", "body_phi_acc22_5", "body_phi_acc45", "body_phi_mae", "head_phi_acc22_5",
                 "head_phi_acc45", "head_phi_mae", "coco_ap")


class Oracle:
    """A perfect predictor: returns the encoded labels of the samples it is shown, in order.

    Crops arrive as [B normal] or [B normal, B flipped]; it encodes the labels of the same crops (computed
    with the crop functions independently of pedrec.eval) so that a correct decode path gives perfect scores.
    With `allocentric` it returns ray-relative phi and says so in ``orientation_frame``.
    """

    def __init__(self, samples, flip_test=False, allocentric=False, input_size=INPUT):
        self.samples, self.flip_test, self.allocentric = list(samples), flip_test, allocentric
        self.input_size, self.cursor, self.calls = input_size, 0, 0
        self.orientation_frame = "allocentric" if allocentric else "camera"

    def _encode(self, s, flip):
        h, w = self.input_size
        center, size = box_to_center_size(s.bbox, w / h, BOX_PADDING)
        j2 = transform_points(s.joints_2d, crop_affine(center, size, (h, w), flip=flip))
        j3, vis = np.asarray(s.joints_3d, float), np.asarray(s.visibility, float)
        body, head = np.asarray(s.body_orientation, float).copy(), np.asarray(s.head_orientation, float).copy()
        if self.allocentric:
            body[1] = camera_to_allocentric_phi(body[1], s.env_position)
            head[1] = camera_to_allocentric_phi(head[1], s.env_position)
        if flip:
            j2, j3, vis = j2[FLIP_PERMUTATION], flip_joints_3d(j3), flip_joint_flags(vis)
            body, head = flip_orientation(body), flip_orientation(head)
        return j2 / [w, h], encode_joints_3d(j3), vis, encode_orientation(np.stack([body, head]))

    def __call__(self, images):
        self.calls += 1
        n = len(images) // (2 if self.flip_test else 1)
        batch = self.samples[self.cursor : self.cursor + n]
        self.cursor += n
        rows = [self._encode(s, False) for s in batch]
        if self.flip_test:
            rows += [self._encode(s, True) for s in batch]
        assert len(rows) == len(images)
        return {k: np.stack([r[i] for r in rows]) for i, k in
                enumerate(("joints_2d", "joints_3d", "visibility", "orientation"))}


class ShiftedOracle(Oracle):
    """The oracle with every 2D joint moved by 5 % of the crop size."""

    def __call__(self, images):
        raw = super().__call__(images)
        raw["joints_2d"] = raw["joints_2d"] + 0.05
        return raw


@pytest.fixture(scope="module")
def sim_dir(tmp_path_factory):
    return make_dataset(tmp_path_factory.mktemp("sim") / "ds", frames=3, persons_per_frame=2, shards=1)


def _samples(path):
    ds, _ = open_samples(str(path))
    return [ds[i] for i in range(len(ds))]


def test_decode_inverts_the_training_encoding(sim_dir):
    """encode_sample (the trainer's contract) -> decode_outputs gives the labels back, flipped crops included."""
    samples = _samples(sim_dir)
    for flip in (False, True):
        enc = [encode_sample(s, AugmentParams(flip=flip), INPUT) for s in samples]
        raw = {"joints_2d": np.stack([e["joints_2d"] for e in enc]),
               "joints_3d": np.stack([e["joints_3d"] for e in enc]),
               "visibility": np.stack([e["visibility"] for e in enc]),
               "orientation": np.stack([np.stack([e["body_orientation"], e["head_orientation"]]) for e in enc])}
        pred = decode_outputs(raw, np.stack([e["crop_affine"] for e in enc]), INPUT)
        if flip:
            pred = unflip_predictions(pred)
        for i, s in enumerate(samples):
            v = s.joints_2d_valid
            np.testing.assert_allclose(pred.joints_2d[i][v], s.joints_2d[v], atol=0.02)
            np.testing.assert_allclose(pred.joints_3d[i], s.joints_3d, atol=0.2)
            assert angular_error(pred.body[i, 1], s.body_orientation[1]) < 1e-3
            assert abs(pred.head[i, 0] - s.head_orientation[0]) < 1e-3
            np.testing.assert_array_equal(pred.visibility[i] > 0.5, s.visibility & v)


def test_unflip_twice_is_identity_and_circular_mean_wraps():
    rng = np.random.default_rng(0)
    p = Predictions(rng.normal(size=(3, NUM_JOINTS, 2)), rng.normal(size=(3, NUM_JOINTS, 3)),
                    rng.random((3, NUM_JOINTS)), rng.uniform(0, 360, (3, 2)), rng.uniform(0, 360, (3, 2)))
    back = unflip_predictions(unflip_predictions(p))
    for name in ("joints_2d", "joints_3d", "visibility", "body", "head"):
        np.testing.assert_allclose(getattr(back, name), getattr(p, name), atol=1e-9)
    np.testing.assert_allclose(circular_mean_deg(np.array([350.0, 100.0]), np.array([10.0, 140.0])), [0.0, 120.0],
                               atol=1e-9)
    # Merging a prediction with the flipped-crop prediction of the same person gives it back exactly.
    merged = merge_flip(p, unflip_predictions(p))
    np.testing.assert_allclose(merged.joints_3d, p.joints_3d, atol=1e-9)
    assert np.all(angular_error(merged.body[:, 1], p.body[:, 1]) < 1e-6)


def test_flip_merge_takes_phi_from_the_more_confident_view():
    z2, z3 = np.zeros((2, NUM_JOINTS, 2)), np.zeros((2, NUM_JOINTS, 3))
    vis = np.zeros((2, NUM_JOINTS))
    # Person 0: the unflipped view says front (0), the flipped one side (90) with more confidence; person 1
    # the other way round. Head: no confidence known, so the circular mean.
    p = Predictions(z2, z3, vis, np.array([[80.0, 0.0], [90.0, 10.0]]), np.array([[90.0, 0.0], [90.0, 350.0]]),
                    np.array([[0.3, np.nan], [0.9, np.nan]]))
    f = unflip_predictions(Predictions(z2, z3, vis, np.array([[100.0, 90.0], [90.0, 200.0]]),
                                       np.array([[90.0, 90.0], [90.0, 10.0]]), np.array([[0.6, 0.5], [0.2, 0.5]])))
    m = merge_flip(p, f)
    np.testing.assert_allclose(m.body, [[90.0, 90.0], [90.0, 10.0]], atol=1e-9)  # theta averaged, phi picked
    np.testing.assert_allclose(m.head[:, 1], [45.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(m.phi_confidence[:, 0], [0.6, 0.9])
    assert np.isnan(m.phi_confidence[:, 1]).all()


def test_model_predictor_phi_confidence_is_the_resultant_of_the_phi_bins(tiny_checkpoint):
    import torch

    from pedrec.eval.inference import load_predictor
    from pedrec.nn.softargmax import circular_resultant

    predictor, _ = load_predictor(str(tiny_checkpoint))
    images = np.random.default_rng(0).normal(size=(2, 3, 64, 64)).astype(np.float32)
    raw = predictor(images)
    assert raw["phi_confidence"].shape == (2, 2)
    with torch.no_grad():
        out = predictor.model(torch.from_numpy(images))
    np.testing.assert_allclose(raw["phi_confidence"][:, 0], circular_resultant(out.body_phi_logits).numpy(), atol=1e-6)
    assert decode_outputs(raw, np.tile(np.eye(2, 3), (2, 1, 1)), (64, 64)).phi_confidence.shape == (2, 2)


@pytest.mark.parametrize(("flip_test", "workers"), [(False, 0), (True, 0), (True, 2)])
def test_oracle_gets_perfect_scores_on_sim_data(sim_dir, flip_test, workers):
    samples = _samples(sim_dir)
    oracle = Oracle(samples, flip_test=flip_test)
    r = evaluate_samples(oracle, samples, "pedrec", flip_test=flip_test, batch_size=4, progress=False,
                         workers=workers)
    m = r.metrics
    assert oracle.cursor == len(samples) == m["n"] == 6 and oracle.calls == 2
    assert m["joint_set"] == "all" and m["flip_test"] is flip_test
    assert m["mpjpe_mm"] < 0.2 and m["pmpjpe_mm"] < 0.2
    for part in ("body", "head"):
        assert m[f"{part}_phi_acc5"] == 1.0 and m[f"{part}_phi_mae"] < 1e-3 and m[f"{part}_phi_n"] == 6
        assert m[f"{part}_theta_mae"] < 1e-3
    assert m["pck_0_05"] == 1.0 and m["pck_0_2"] == 1.0 and m["visibility_acc"] == 1.0
    assert m["coco_ap"] == pytest.approx(1.0)
    assert [row["action"] for row in r.tables["action"]] == ["stand", "walk", "all"]
    assert r.tables["distance"][-1]["n"] == 6


def test_allocentric_predictor_is_converted_to_camera_frame(sim_dir):
    samples = _samples(sim_dir)
    r = evaluate_samples(Oracle(samples, allocentric=True), samples, "pedrec", progress=False)
    assert r.metrics["orientation_frame"] == "allocentric" and r.orientation_frame == "allocentric"
    assert r.metrics["body_phi_mae"] < 1e-3 and r.metrics["head_phi_acc5"] == 1.0
    assert r.metrics["allocentric_body_phi_mae"] < 1e-3 and r.metrics["allocentric_head_phi_n"] == 6
    # The predictions keep the model's own phi beside the camera-frame one.
    own = np.array([camera_to_allocentric_phi(s.body_orientation[1], s.env_position) for s in samples])
    assert np.all(angular_error(r.predictions.model_phi[:, 0], own) < 1e-3)
    assert np.all(angular_error(r.predictions.body[:, 1], [s.body_orientation[1] for s in samples]) < 1e-3)
    # The ray comes from the predicted hip pixel and K (what inference has), not from the GT 3D position:
    # a 2D prediction shifted sideways turns the converted phi by the ray's change, while the raw
    # allocentric output still scores perfectly.
    assert r.metrics["allocentric_rays_from_predicted_hip"] == 6
    shifted = evaluate_samples(ShiftedOracle(samples, allocentric=True), samples, "pedrec", progress=False)
    assert shifted.metrics["allocentric_body_phi_mae"] < 1e-3
    assert 0.05 < shifted.metrics["body_phi_mae"] < 10.0
    # Read as camera-frame angles, the same allocentric outputs are wrong for off-centre persons.
    wrong = Oracle(samples, allocentric=True)
    wrong.orientation_frame = "camera"
    m = evaluate_samples(wrong, samples, "pedrec", progress=False).metrics
    assert m["body_phi_mae"] > 1.0 and "allocentric_body_phi_mae" not in m
    # A camera-frame predictor's predictions carry no second copy of phi.
    assert evaluate_samples(Oracle(samples), samples, "pedrec", progress=False).predictions.model_phi is None


def test_eval_of_an_allocentric_checkpoint_reports_both_frames(sim_dir, make_tiny_checkpoint, tmp_path):
    from pedrec.cli import main

    out = tmp_path / "allo"
    assert main(["eval", "--checkpoint", str(make_tiny_checkpoint("allocentric")), "--data", str(sim_dir),
                 "--out", str(out), "--no-progress"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["orientation_frame"] == "allocentric" and m["allocentric_rays_from_predicted_hip"] == 6
    assert 0.0 <= m["allocentric_body_phi_mae"] <= 180.0
    with np.load(out / "predictions.npz", allow_pickle=False) as z:
        gt_own = camera_to_allocentric_phi(z["gt_body"][:, 1], z["gt_position"])
        own = angular_error(z["pred_body_phi_allocentric"], gt_own).mean()
        assert abs(own - m["allocentric_body_phi_mae"]) < 1e-9
        # the camera-frame phi is the model's phi turned through the ray of the predicted hip pixel
        assert not np.allclose(z["pred_body"][:, 1], z["pred_body_phi_allocentric"])


def test_old_checkpoint_evaluates_as_before(sim_dir, make_tiny_checkpoint, tmp_path):
    """The compatibility read: a checkpoint written before orientation_frame was a model setting (the frame in
    extra["config"]) gives the same metrics as the same weights saved today."""
    import torch

    from pedrec.cli import main

    new = make_tiny_checkpoint("allocentric")
    data = torch.load(new, weights_only=True)
    data["model_config"].pop("orientation_frame")
    data["extra"] = {"config": {"orientation_frame": "allocentric", "seed": 0}}
    old = tmp_path / "old.pt"
    torch.save(data, old)
    metrics = {}
    for name, ckpt in (("new", new), ("old", old)):
        assert main(["eval", "--checkpoint", str(ckpt), "--data", str(sim_dir), "--out", str(tmp_path / name),
                     "--no-progress"]) == 0
        metrics[name] = json.loads((tmp_path / name / "metrics.json").read_text())
        metrics[name].pop("info")
    assert metrics["old"] == metrics["new"] and metrics["old"]["orientation_frame"] == "allocentric"


def test_coco_spec_oracle_ap_is_one_also_on_a_subset(shared_data):
    ann = shared_data / "coco_sample" / "test_coco.json"
    spec = parse_spec(f"coco:{ann}:{ann.parent}")
    assert spec.kind == "coco" and spec.images == ann.parent and spec.path == ann
    ds, _ = open_samples(spec)
    samples = [ds[i] for i in range(len(ds))]
    assert len(samples) == 12  # 14 annotations, two with no keypoints
    for limit in (None, 5):
        r = evaluate_samples(Oracle(samples), samples, "coco", coco_annotation_file=ann, limit=limit, progress=False)
        assert r.metrics["coco_ap"] == pytest.approx(1.0) and r.metrics["pck_0_2"] == 1.0
        assert r.metrics["mpjpe_mm"] is None and r.metrics["body_phi_mae"] is None
    # 2D predictions shifted by 5 % of the crop score worse, but above zero.
    shifted = evaluate_samples(ShiftedOracle(samples), samples, "coco", coco_annotation_file=ann, progress=False)
    assert 0.0 < shifted.metrics["coco_ap"] < 0.9


def test_mebow_spec_scores_body_phi_on_the_labelled_subset(shared_data, tmp_path):
    ann = shared_data / "coco_sample" / "test_coco.json"
    mebow = tmp_path / "val_hoe.json"
    mebow.write_text(json.dumps({"785_442619": 0, "40083_198196": 90, "197388_531914": 355}))
    ds, spec = open_samples(f"mebow:{mebow},coco={ann}")
    samples = [ds[i] for i in range(len(ds))]
    assert spec.kind == "mebow" and len(samples) == 3
    assert sorted(float(s.body_orientation[1]) for s in samples) == [85.0, 90.0, 180.0]  # MEBOW deg + 90
    r = evaluate_samples(Oracle(samples), samples, "mebow", coco_annotation_file=ann, progress=False)
    m = r.metrics
    assert m["body_phi_n"] == 3 and m["body_phi_mae"] < 1e-3 and m["body_theta_mae"] is None
    assert m["coco_ap"] == pytest.approx(1.0)  # only the three evaluated persons count


def _write_h36m(root, frames=2):
    """A minimal mmpose-layout H36M test split (no cameras file): two actions, the canonical pose 5 m away."""
    import cv2

    from pedrec.dataset.testing import CANONICAL_POSE_MM
    from pedrec.skeleton import to_h36m17

    names, parts, S = [], [], []
    for seq in ("S9_Directions_1.54138969", "S11_Walking.55011271"):
        subject = seq.split("_")[0]
        (root / "images" / subject / seq).mkdir(parents=True)
        for i in range(frames):
            name = f"{subject}/{seq}/{seq}_{5 * i + 1:06d}.jpg"
            cv2.imwrite(str(root / "images" / name), np.full((120, 160, 3), 30 * i, np.uint8))
            cam = (to_h36m17(CANONICAL_POSE_MM) + [100.0 * i, 0.0, 5000.0]) * [1e-3, -1e-3, 1e-3]
            uv = np.stack([80 + 150 * cam[:, 0] / cam[:, 2], 60 + 150 * cam[:, 1] / cam[:, 2]], axis=1)
            names.append(name)
            parts.append(np.concatenate([uv, np.ones((17, 1))], axis=1))
            S.append(np.concatenate([cam, np.ones((17, 1))], axis=1))
    ann = root / "annotation_body3d" / "fps10"
    ann.mkdir(parents=True)
    np.savez(ann / "h36m_test.npz", imgname=np.array(names), part=np.array(parts), S=np.array(S),
             center=np.zeros((len(names), 2)), scale=np.ones(len(names)))
    return root


def test_h36m_spec_scores_h36m17_joints_per_action(tmp_path):
    ds, spec = open_samples(f"h36m:{_write_h36m(tmp_path / 'h36m')},split=test")
    samples = [ds[i] for i in range(len(ds))]
    r = evaluate_samples(Oracle(samples, flip_test=True), samples, spec.kind, flip_test=True, progress=False)
    m = r.metrics
    assert spec.kind == "h36m" and m["joint_set"] == "h36m17" and m["n_3d"] == 4
    assert m["mpjpe_mm"] < 0.2 and m["mpjpe_action_mean_mm"] < 0.2 and m["body_phi_mae"] is None
    assert [row["action"] for row in r.tables["action"]] == sorted({s.action for s in samples}) + ["all"]
    assert len(r.tables["action"]) == 3


def test_eval_cli_writes_metrics_report_and_predictions(sim_dir, tiny_checkpoint, tmp_path, capsys):
    from pedrec.cli import main

    for flip in (False, True):
        out = tmp_path / f"out_{flip}"
        args = ["eval", "--checkpoint", str(tiny_checkpoint), "--data", str(sim_dir), "--out", str(out),
                "--batch-size", "4", "--no-progress"] + (["--flip-test", "--workers", "2"] if flip else [])
        assert main(args) == 0
        m = json.loads((out / "metrics.json").read_text())
        for key in REQUIRED_KEYS:
            assert key in m
        assert m["flip_test"] is flip and m["n"] == 6
        assert 0 < m["mpjpe_mm"] < 3000 and 0 < m["pmpjpe_mm"] <= m["mpjpe_mm"] + 1e-6
        for key in ("body_phi_acc22_5", "body_phi_acc45", "head_phi_acc22_5", "head_phi_acc45", "coco_ap"):
            assert 0.0 <= m[key] <= 1.0
        assert 0.0 <= m["body_phi_mae"] <= 180.0 and m["body_phi_acc22_5"] <= m["body_phi_acc45"]
        assert m["info"]["persons_per_second"] > 0
        report = (out / "report.md").read_text()
        assert "| label | Acc(5) % |" in report and "## Per action" in report and "## Per distance" in report
        assert "## Summary (paper layout)" in report and "| stand | walk | mean |" in report
        with np.load(out / "predictions.npz", allow_pickle=False) as z:
            assert z["pred_joints_3d"].shape == (6, NUM_JOINTS, 3) and z["gt_actions"].shape == (6,)
            assert np.all((z["pred_body"][:, 1] >= 0) & (z["pred_body"][:, 1] < 360))
    assert "persons/s" in capsys.readouterr().out
    assert main(["eval", "--checkpoint", str(tiny_checkpoint), "--out", str(tmp_path / "x")]) == 1


def test_sim2real_oracle_scores_and_contact_sheet(shared_data, tmp_path):
    import cv2

    from pedrec.dataset.kinds import open_kind
    from pedrec.eval.sim2real import orientation_contact_sheet, real_2d_metrics, real_orientation

    ann = shared_data / "coco_sample" / "test_coco.json"
    persons = shared_data / "real_persons" / "persons.json"
    coco, real = open_kind("coco", ann), open_kind("real_persons", persons)
    with_kp = [real[i] for i in range(len(real)) if real[i].has_2d]
    oracle = Oracle([coco[i] for i in range(len(coco))] + with_kp)
    r = real_2d_metrics(oracle, ann, ann.parent, persons)
    assert (r["n_coco_sample"], r["n_real_persons"]) == (12, 45)
    assert r["real_2d_ap"] == pytest.approx(1.0) and r["real_pck02"] == 1.0
    assert r["real_persons_ap"] == pytest.approx(1.0)

    all_real = [real[i] for i in range(len(real))]
    result = real_orientation(Oracle(all_real), persons)
    assert "metrics" not in result and len(result["persons"]) == 104
    sheet = orientation_contact_sheet(result, tmp_path / "sheet.png", columns=13)
    img = cv2.imread(sheet)
    assert img is not None and img.shape[1] == 13 * 96 and img.shape[0] == 8 * (128 + 38) and img.std() > 10


def test_real_orientation_scores_labelled_persons_beside_constant_guesses(shared_data, tmp_path):
    from dataclasses import replace

    from pedrec.dataset.kinds import open_kind
    from pedrec.dataset.real_persons import read_phi_labels
    from pedrec.eval.sim2real import persons_table, real_orientation

    persons = shared_data / "real_persons" / "persons.json"
    labels = read_phi_labels(shared_data / "real_persons" / "body_phi_dev.json")
    real = open_kind("real_persons", persons)
    ids = [real[i].key for i in range(len(real))]
    labelled = [k for k in ids if k in labels]
    assert len(labelled) == 49
    # An oracle that is right on all labelled persons but three, which it gets 20, 60 and 150 deg wrong.
    wrong = {labelled[0]: 20.0, labelled[1]: 60.0, labelled[2]: 150.0}
    shown = []
    for i in range(len(real)):
        s = real[i]
        phi = (labels.get(s.key, 123.0) + wrong.get(s.key, 0.0)) % 360.0
        shown.append(replace(s, body_orientation=np.array([90.0, phi]), head_orientation=np.array([90.0, phi])))
    r = real_orientation(Oracle(shown), persons, labels)
    m = r["metrics"]
    assert m["n"] == 49 and m["gross"] == 1
    assert m["acc22_5"] == pytest.approx(47 / 49) and m["acc45"] == pytest.approx(47 / 49)
    assert m["mae"] == pytest.approx(230.0 / 49, abs=1e-3)
    rows = {row["id"]: row for row in r["persons"]}
    assert rows[labelled[2]]["error"] == pytest.approx(150.0, abs=1e-3)
    unlabelled = next(k for k in ids if k not in labels)
    assert "label" not in rows[unlabelled] and rows[unlabelled]["body_phi"] == pytest.approx(123.0, abs=1e-3)
    # constant guesses are scored on the same labels: 270 deg must give the 34.7 % / 44.9 % / 14 gross
    c270 = r["constant_guesses"]["270"]
    assert round(100 * c270["acc22_5"], 1) == 34.7 and round(100 * c270["acc45"], 1) == 44.9 and c270["gross"] == 14
    assert any(k.startswith("best_") for k in r["constant_guesses"])
    table = persons_table(r)
    assert "| model | 95.9 | 95.9 |" in table and f"| {labelled[2]} |" in table
    with pytest.raises(ValueError, match="does not hold"):
        real_orientation(Oracle(shown), persons, {"p999": 10.0})


@pytest.mark.slow
def test_sim2real_cli_writes_figures_table_and_sheet(shared_data, tiny_checkpoint, tmp_path):
    from pedrec.cli import main

    out = tmp_path / "s2r"
    assert main(["sim2real", "--checkpoint", str(tiny_checkpoint), "--data", str(shared_data), "--out", str(out),
                 "--batch-size", "16"]) == 0
    r = json.loads((out / "sim2real.json").read_text())
    for key in ("real_body_phi_acc22_5", "real_body_phi_acc45", "real_body_phi_mae", "real_body_phi_gross90",
                "real_2d_ap", "real_pck02"):
        assert r[key] is not None
    assert r["real_body_phi_n"] == 49 and len(r["persons"]) == 104
    assert "constant 270 deg" in (out / "real_persons_orientation.md").read_text()
    assert (out / "real_persons_orientation.png").is_file()


def test_decode_report_spec_and_predict_modules_import_without_torch():
    import subprocess
    import sys

    code = ("import sys\n"
            "import pedrec.eval.decode, pedrec.eval.report, pedrec.eval.inference, pedrec.dataset.spec\n"
            "import pedrec.predict, pedrec.draw, pedrec.commands.eval_cmd, pedrec.commands.predict_cmd\n"
            "bad = [m for m in ('torch', 'mujoco', 'simgen') if m in sys.modules]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


@pytest.mark.slow
def test_eval_cli_on_real_specs_fills_2d_keys(shared_data, tiny_checkpoint, tmp_path):
    from pedrec.cli import main

    ann = shared_data / "coco_sample" / "test_coco.json"
    persons = shared_data / "real_persons" / "persons.json"
    for spec in (f"coco:{ann}:{ann.parent}", f"real_persons:{persons}"):
        out = tmp_path / spec.split(":")[0]
        assert main(["eval", "--checkpoint", str(tiny_checkpoint), "--data", spec, "--out", str(out),
                     "--limit", "4", "--bf16", "--no-progress"]) == 0
        m = json.loads((out / "metrics.json").read_text())
        assert m["n"] == 4 and 0.0 <= m["coco_ap"] <= 1.0 and 0.0 <= m["pck_0_2"] <= 1.0
        assert m["mpjpe_mm"] is None and m["body_phi_mae"] is None and m["info"]["bf16"] is True
        assert "## 2D pose" in (out / "report.md").read_text()


def test_flip_test_is_mirror_symmetric_with_a_real_model(tiny_checkpoint):
    """Flip-test predictions on a mirrored image are the mirrored flip-test predictions of the original."""
    from pedrec.eval.inference import load_predictor, predict_image_boxes
    from pedrec.geometry import flip_joints_2d

    predictor, _ = load_predictor(str(tiny_checkpoint))
    rng = np.random.default_rng(3)
    image = rng.integers(0, 255, (120, 160, 3), dtype=np.uint8)
    width = image.shape[1]
    box = [30.0, 12.0, 50.0, 90.0]
    mirrored_box = [width - box[0] - box[2], box[1], box[2], box[3]]
    p = predict_image_boxes(predictor, image, [box], flip_test=True)
    q = predict_image_boxes(predictor, np.ascontiguousarray(image[:, ::-1]), [mirrored_box], flip_test=True)
    np.testing.assert_allclose(q.joints_2d, flip_joints_2d(p.joints_2d, width), atol=0.05)
    np.testing.assert_allclose(q.joints_3d, flip_joints_3d(p.joints_3d), atol=0.5)
    np.testing.assert_allclose(q.visibility, flip_joint_flags(p.visibility), atol=1e-4)
    assert np.all(angular_error(q.body[:, 1], flip_orientation(p.body)[:, 1]) < 0.05)
    np.testing.assert_allclose(q.head[:, 0], p.head[:, 0], atol=0.05)
    # Without the flip test the same property does not hold for a random network.
    p1 = predict_image_boxes(predictor, image, [box])
    q1 = predict_image_boxes(predictor, np.ascontiguousarray(image[:, ::-1]), [mirrored_box])
    assert np.abs(q1.joints_3d - flip_joints_3d(p1.joints_3d)).max() > 1.0
