"""simreg_drake.experiments.bench on the full body: the plant replaying a walk."""


def test_plant_replay_reproduces_the_walk():
    """The plant alone fed the walk's recorded servo targets and feed-forward ends where the walk's torso ended."""
    from simreg_drake.experiments.bench import plant_replay
    from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
    out = plant_replay(mighty_dynamic_walk_config(), 0.3)
    assert out["replay_torso_error_m"] < 1e-5
    assert out["walk"] > 0 and out["replay"] > 0 and out["standing"] > 0
