import json
import os
import subprocess
import sys

import pytest
import yaml

from .conftest import tiny_config_dict


@pytest.mark.slow
def test_two_process_gloo_run_stays_in_sync(tiny_dataset, tmp_path):
    data = tiny_config_dict(tiny_dataset)
    data["data"]["epoch_size"] = 8  # 4 per rank, 2 steps of 2
    data["stages"] = [{"name": "s", "frozen_epochs": 1, "unfrozen_epochs": 1, "lr": 2e-3}]
    path = tmp_path / "ddp.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2",
           "-m", "pedrec.cli", "train", "--config", str(path), "--out", str(out)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [r["epoch"] for r in rows] == [0, 1]
    assert all(r["ranks_in_sync"] for r in rows)  # all-gathered parameter checksums equal after each epoch
    assert all(r["samples"] == 8 and r["steps"] == 2 for r in rows)
    assert "| processes | 2 |" in (out / "protocol.md").read_text()
