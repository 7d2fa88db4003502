"""simreg_drake.cli: --realistic applies config.realistic() to mighty-dynamic only, under a --config file."""

import argparse

import pytest

from simreg_drake.cli.commands import config_from_args
from simreg_drake.cli.parser import build_parser
from simreg_drake.errors import ConfigError
from simreg_drake.models.registry import model_spec


def test_walk_realistic_sets_the_realistic_plant(tmp_path):
    """walk --model mighty-dynamic --realistic: the realistic fields; a --config file's fields go over them."""
    args = build_parser().parse_args(["walk", "--model", "mighty-dynamic", "--realistic", "--stride", "0.08"])
    cfg = config_from_args(args, model_spec("mighty-dynamic"))
    assert cfg.full_body.sensors and cfg.full_body.friction == 0.5 and cfg.stride_m == 0.08
    f = tmp_path / "c.yaml"
    f.write_text("full_body:\n  ground_slope_deg: -3.0\n")
    args = build_parser().parse_args(["walk", "--model", "mighty-dynamic", "--realistic", "--config", str(f)])
    cfg = config_from_args(args, model_spec("mighty-dynamic"))
    assert cfg.full_body.ground_slope_deg == -3.0 and cfg.full_body.sensors
    plain = config_from_args(build_parser().parse_args(["walk", "--model", "mighty-dynamic"]),
                             model_spec("mighty-dynamic"))
    assert not plain.full_body.sensors


def test_realistic_is_refused_for_the_pendulum():
    """--realistic with the pendulum is a ConfigError naming the option."""
    args = build_parser().parse_args(["walk", "--realistic"])
    with pytest.raises(ConfigError, match="--realistic"):
        config_from_args(args, model_spec("pendulum"))
    assert isinstance(args, argparse.Namespace)
