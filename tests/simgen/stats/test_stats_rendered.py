"""Statistics of a really rendered SIM-Circle dataset: its body-phi histogram is uniform."""

import pytest

from simgen.generate.job import run_render
from simgen.scene.scenario_config import load_scenario
from simgen.stats.compute import dataset_stats
from simgen.stats.labels import from_pedrec

# Small frames and near cameras keep the test quick; the orientation coverage is what is under test. Six episodes
# of 64 frames (each actor's frames spread over one lap) cover phi as evenly as 16 of 24 did (seeds 11-13: body
# entropy >= 0.992 either way) at 60% of the cost: fewer scenes to build and bodies to dress. The lofted bodies
# (the planner's orientations do not depend on the body model) take 60% of the time of skinned Anny bodies.
SMALL = ["render.width=128", "render.height=96", "render.shadow_size=0", "shards=1", "episodes_per_shard=6",
         "frames_per_episode=64", "actors.count=[3, 4]", "camera.distance_m=[4, 9]", "camera.fovy_deg=[60, 70]",
         "labels.min_visible_pixels=15", "environment.props={}", "sensor.noise_std=[0, 0]", "sensor.blur_share=0",
         "humanoid.body_model=lofted"]


@pytest.mark.slow
def test_rendered_circle_dataset_is_uniform_in_body_phi(tmp_path):
    out = tmp_path / "circle"
    summary = run_render(load_scenario("circle", SMALL), 11, out, workers=1, quiet=True)
    s = dataset_stats(from_pedrec(out))
    assert s["n"] == summary["person_frames"] >= 700
    assert s["body_phi_entropy"] >= 0.99, s["body_phi_entropy"]
    assert s["head_phi_entropy"] >= 0.97, s["head_phi_entropy"]
