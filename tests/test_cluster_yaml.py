"""cluster.yaml: a Ray cluster-launcher config that parses and names the fields Ray requires."""

from __future__ import annotations

from pathlib import Path

import yaml

CLUSTER = Path(__file__).resolve().parents[1] / "cluster.yaml"


def _config() -> dict:
    return yaml.safe_load(CLUSTER.read_text())


def test_cluster_yaml_has_ray_required_fields():
    cfg = _config()
    # Required by Ray's cluster-launcher schema (ray/autoscaler/ray-schema.json): cluster_name, provider.
    for key in ("cluster_name", "provider", "max_workers", "available_node_types", "head_node_type"):
        assert key in cfg, key
    assert cfg["provider"]["type"]
    types = cfg["available_node_types"]
    assert cfg["head_node_type"] in types
    assert any(name != cfg["head_node_type"] for name in types), "expected a worker node type"
    for name, node in types.items():
        assert "node_config" in node and "resources" in node, name
        assert node.get("min_workers", 0) <= node.get("max_workers", cfg["max_workers"]), name
    assert any("pip install" in c for c in cfg["setup_commands"]), "setup must install the project"
    assert any("ray start --head" in c for c in cfg["head_start_ray_commands"])
    assert any("ray start" in c and "--address" in c for c in cfg["worker_start_ray_commands"])


def test_cluster_yaml_validates_against_rays_schema():
    import json

    import jsonschema
    import ray.autoscaler

    schema_path = Path(ray.autoscaler.__file__).parent / "ray-schema.json"
    jsonschema.validate(_config(), json.loads(schema_path.read_text()))
